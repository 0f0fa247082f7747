"""Checks on what tools/plot-log writes and prints, shared by the plot-log tests."""
import os
import re
import struct
import subprocess
import sys

import lcm
import matplotlib.image
import numpy as np
import pinocchio as pin
import yaml

import tandem

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def plot_log(*args):
    """plot-log's completed process."""
    return subprocess.run([sys.executable, os.path.join(ROOT, "tools", "plot-log"), *args],
                          capture_output=True, text=True, timeout=120)


def check_png(path):
    """A PNG file of a real figure: valid signature and header, at least 400 x 300 pixels, and
    not one colour: at least 2 % of the pixels drawn and many colours."""
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR", f"{path}: not a PNG"
    width, height = struct.unpack(">II", head[16:24])
    assert width >= 400 and height >= 300, f"{path}: {width} x {height}"
    pixels = matplotlib.image.imread(path)[:, :, :3]
    drawn = np.mean(np.any(pixels < 0.98, axis=2))
    colours = len(np.unique((pixels * 255).astype(np.uint8).reshape(-1, 3), axis=0))
    assert drawn > 0.02 and colours > 20, f"{path}: {drawn:.1%} drawn, {colours} colours"


def newest_states(log_file):
    """{robot_id: the robot_state_t with the largest utime} in the log (others skipped)."""
    newest = {}
    fingerprint = tandem.robot_state_t._get_packed_fingerprint()
    for event in lcm.EventLog(log_file):
        if event.data[:8] != fingerprint:
            continue
        try:
            s = tandem.robot_state_t.decode(event.data)
        except Exception:  # a truncated state
            continue
        if s.robot_id in newest and s.utime < newest[s.robot_id].utime:
            continue
        if np.all(np.isfinite(s.q)):
            newest[s.robot_id] = s
    return newest


def tcp_position(robot_yaml, state, frame):
    """Pinocchio's position of frame at the state (joints matched by name)."""
    with open(robot_yaml, encoding="utf-8") as f:
        urdf = yaml.safe_load(f)["urdf"]
    model = pin.buildModelFromUrdf(os.path.join(os.path.dirname(robot_yaml), urdf))
    data = model.createData()
    q = pin.neutral(model)
    for name, value in zip(state.joint_names, state.q):
        q[model.joints[model.getJointId(name)].idx_q] = value
    pin.framesForwardKinematics(model, data, q)
    return data.oMf[model.getFrameId(frame)].translation


def printed_final(stdout, robot, frame):
    """The final TCP position that plot-log printed for robot's frame."""
    m = re.search(rf"{robot} {frame} final \(([-\d.]+), ([-\d.]+), ([-\d.]+)\) m", stdout)
    assert m, f"no final position of {robot} {frame} in:\n{stdout}"
    return np.array([float(v) for v in m.groups()])


def check_final_tcp(stdout, log_file, robot, frame):
    """The printed final TCP position is Pinocchio's at the newest state of the log."""
    state = newest_states(log_file)[robot]
    expected = tcp_position(os.path.join(ROOT, "config", "robots", f"{robot}.yaml"), state, frame)
    got = printed_final(stdout, robot, frame)
    assert np.abs(got - expected).max() < 1e-6, f"{robot} {frame}: printed {got}, FK {expected}"
    return got
