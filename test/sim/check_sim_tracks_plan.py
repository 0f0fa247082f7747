"""tandem-sim and `tandem solve --publish` as two processes over UDP multicast (run it through
tools/netns-run, which sets TANDEM_LCM_URL): the simulated robot receives the plan, tracks it, and
its last published state puts the TCP on the scenario's target (1 mm, 0.01 rad, checked with
Pinocchio); no published state leaves the joint limits.

Usage: check_sim_tracks_plan.py TANDEM TANDEM_SIM SCENARIO.yaml (generated types on PYTHONPATH)
"""
import os
import select
import sys

import lcm
import numpy as np
import pinocchio as pin
import yaml

import sim_and_plan
import tandem as msgs

tandem_bin, sim_bin, scenario_file = sys.argv[1:4]
url = os.environ["TANDEM_LCM_URL"]
scenario = yaml.safe_load(open(scenario_file))
robot_entry = scenario["robots"][0]
robot_yaml_file = os.path.join(os.path.dirname(scenario_file), robot_entry["description"])
robot_yaml = yaml.safe_load(open(robot_yaml_file))
model = pin.buildModelFromUrdf(os.path.join(os.path.dirname(robot_yaml_file), robot_yaml["urdf"]))
data = model.createData()
target = robot_entry["waypoints"][-1][0]

states = []
bus = lcm.LCM(url)
bus.subscribe("TANDEM_ROBOT_STATE", lambda channel, raw: states.append(msgs.robot_state_t.decode(raw)))

sim = sim_and_plan.start(tandem_bin, sim_bin, scenario_file)
while sim.poll() is None:
    if select.select([bus.fileno()], [], [], 0.05)[0]:
        bus.handle()
for _ in range(100):  # what is still queued
    if not select.select([bus.fileno()], [], [], 0.01)[0]:
        break
    bus.handle()
out = sim.stdout.read()
assert sim.returncode == 0, out
assert "1 plans received" in out and "0 messages refused" in out, out
assert len(states) > 450, f"{len(states)} states received"

def q_of(state):
    q = pin.neutral(model)
    for name, value in zip(state.joint_names, state.q):
        j = model.getJointId(name)
        idx = model.joints[j].idx_q
        if model.joints[j].nq == 2:
            q[idx], q[idx + 1] = np.cos(value), np.sin(value)
        else:
            q[idx] = value
    return q

for s in states:
    for name, value in zip(s.joint_names, s.q):
        j = model.getJointId(name)
        idx = model.joints[j].idx_q
        if model.joints[j].nq == 1:
            lo, hi = model.lowerPositionLimit[idx], model.upperPositionLimit[idx]
            assert lo - 1e-3 <= value <= hi + 1e-3, f"{name} = {value} beyond [{lo}, {hi}]"

pin.framesForwardKinematics(model, data, q_of(states[-1]))
tcp = data.oMf[model.getFrameId(target["frame"])]
position_error = np.linalg.norm(tcp.translation - np.array(target["position"]))
assert position_error < 1e-3, f"TCP {position_error} m from the target"
if "orientation" in target:
    w, x, y, z = target["orientation"]
    R = pin.Quaternion(w, x, y, z).toRotationMatrix()
    angle = np.linalg.norm(pin.log3(R.T @ tcp.rotation))
    assert angle < 1e-2, f"TCP {angle} rad from the target"
print(f"{len(states)} states, final TCP error {position_error:.2e} m: 1 passed, 0 failed")
