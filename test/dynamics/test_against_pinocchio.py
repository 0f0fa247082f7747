"""Tandem's dynamics against Pinocchio (an independent implementation, test-only dependency).

For each URDF: `tandem eval` is fed random states and its frame poses, Jacobians (world, local,
local-world-aligned), RNEA, ABA and CRBA are compared with Pinocchio's, joint by joint name, to
1e-9 relative. Pinocchio puts continuous joints as (cos, sin) in q, and orders sibling branches by
joint name; both are mapped here.
Usage: test_against_pinocchio.py TANDEM_BINARY URDF [URDF ...]; a URDF named erd:PATH is PATH in the
robots folder of the PyPI package example-robot-data.
"""
import json
import os
import subprocess
import sys
import sysconfig

import numpy as np
import pinocchio as pin

TOL = 1e-9
STATES = 100


def rel_err(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return np.linalg.norm(a - b) / max(1.0, np.linalg.norm(b))


def check_urdf(tandem, path, rng):
    pm = pin.buildModelFromUrdf(path)
    pdata = pm.createData()
    proc = subprocess.run([tandem, "eval", path], input="", capture_output=True, text=True)
    if proc.returncode != 0:
        raise AssertionError(f"{path}: tandem eval failed: {proc.stderr.strip()}")
    header = json.loads(proc.stdout.splitlines()[0])
    joints, frames = header["joints"], header["frames"]
    n = len(joints)
    assert n == pm.nv, f"{path}: tandem has {n} DOF, pinocchio {pm.nv}"
    # Tandem index -> pinocchio (idx_q, idx_v, continuous)
    pin_of = []
    for name in joints:
        jid = pm.getJointId(name)
        assert jid < pm.njoints, f"{path}: pinocchio has no joint {name}"
        jm = pm.joints[jid]
        pin_of.append((jm.idx_q, jm.idx_v, jm.nq == 2))
    lo, hi = pm.lowerPositionLimit, pm.upperPositionLimit

    states = []
    lines = []
    for _ in range(STATES):
        q = np.empty(n)
        for i, (iq, _, cont) in enumerate(pin_of):
            a, b = (-np.pi, np.pi) if cont else (max(lo[iq], -3.0), min(hi[iq], 3.0))
            q[i] = rng.uniform(a, b)
        qd, qdd = rng.uniform(-2, 2, n), rng.uniform(-2, 2, n)
        tau = rng.uniform(-10, 10, n)
        states.append((q, qd, qdd, tau))
        lines.append(" ".join(f"{x:.17g}" for x in np.concatenate([q, qd, qdd, tau])))
    proc = subprocess.run([tandem, "eval", path], input="\n".join(lines) + "\n",
                          capture_output=True, text=True)
    assert proc.returncode == 0, f"{path}: {proc.stderr}"
    outputs = [json.loads(l) for l in proc.stdout.splitlines()[1:]]
    assert len(outputs) == STATES

    perm = np.array([iv for _, iv, _ in pin_of])  # tandem i -> pinocchio v index
    worst = {}

    def record(key, err):
        worst[key] = max(worst.get(key, 0.0), err)

    frame_ids = []
    for name in frames:
        assert pm.existFrame(name, pin.BODY), f"{path}: pinocchio has no frame {name}"
        frame_ids.append(pm.getFrameId(name, pin.BODY))

    for (q, qd, qdd, tau), out in zip(states, outputs):
        qp = np.zeros(pm.nq)
        vp, ap, tp = np.zeros(pm.nv), np.zeros(pm.nv), np.zeros(pm.nv)
        for i, (iq, iv, cont) in enumerate(pin_of):
            if cont:
                qp[iq], qp[iq + 1] = np.cos(q[i]), np.sin(q[i])
            else:
                qp[iq] = q[i]
            vp[iv], ap[iv], tp[iv] = qd[i], qdd[i], tau[i]
        pin.forwardKinematics(pm, pdata, qp)
        pin.updateFramePlacements(pm, pdata)
        pin.computeJointJacobians(pm, pdata, qp)
        for fid, fo in zip(frame_ids, out["frames"]):
            oMf = pdata.oMf[fid]
            record("frame position", rel_err(fo["position"], oMf.translation))
            record("frame rotation", rel_err(fo["rotation"], oMf.rotation))
            for key, rf in (("jacobian_world", pin.WORLD), ("jacobian_local", pin.LOCAL),
                            ("jacobian_local_world_aligned", pin.LOCAL_WORLD_ALIGNED)):
                Jp = pin.getFrameJacobian(pm, pdata, fid, rf)[:, perm]
                record(key, rel_err(fo[key], Jp))
        record("rnea", rel_err(out["rnea"], pin.rnea(pm, pdata, qp, vp, ap)[perm]))
        record("aba", rel_err(out["aba"], pin.aba(pm, pdata, qp, vp, tp)[perm]))
        M = pin.crba(pm, pdata, qp)
        M = np.triu(M) + np.triu(M, 1).T
        record("crba", rel_err(out["crba"], M[np.ix_(perm, perm)]))
    return n, len(frames), worst


ERD = os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix", "share", "example-robot-data",
                   "robots")


def main():
    tandem = sys.argv[1]
    urdfs = [os.path.join(ERD, a[4:]) if a.startswith("erd:") else a for a in sys.argv[2:]]
    assert urdfs, "no URDF given"
    rng = np.random.default_rng(20261213)
    failed = 0
    for path in urdfs:
        try:
            n, nf, worst = check_urdf(tandem, path, rng)
        except AssertionError as e:
            print(f"FAIL {e}")
            failed += 1
            continue
        bad = {k: v for k, v in worst.items() if not v <= TOL}
        status = "FAIL" if bad else "ok"
        failed += bool(bad)
        print(f"{status} {path}: {n} DOF, {nf} frames, worst relative error "
              + ", ".join(f"{k} {v:.1e}" for k, v in sorted(worst.items())))
    print(f"{len(urdfs) - failed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
