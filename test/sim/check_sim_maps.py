"""tandem-sim's obstacle maps over UDP multicast (run it through tools/netns-run, which sets
TANDEM_LCM_URL): with --map, --moving-box and --map-rate it sends octomap_t on TANDEM_OCTOMAP at
the rate asked for, one more when the box appears, each decodable, in the world frame, an OcTree
in OctoMap's binary format at the static map's resolution, stamped with the simulated clock; the
box's voxels make the map grow once it is there.

Usage: check_sim_maps.py TANDEM_SIM SCENARIO.yaml MAP.bt (generated types on PYTHONPATH)
"""
import os
import select
import subprocess
import sys

import lcm

import tandem as msgs

sim_bin, scenario_file, map_file = sys.argv[1:4]
maps = []
bus = lcm.LCM(os.environ["TANDEM_LCM_URL"])
bus.subscribe("TANDEM_OCTOMAP", lambda channel, raw: maps.append(msgs.octomap_t.decode(raw)))
sim = subprocess.Popen(
    [sim_bin, scenario_file, "--duration", "1", "--speed", "2", "--start-utime", "0",
     "--map", map_file, "--moving-box", "1.0", "0.0", "1.0", "0.2", "0.2", "0.2", "0", "-0.5", "0",
     "--box-time", "0.3", "--map-rate", "5"],
    stdout=subprocess.PIPE, text=True)
while sim.poll() is None:
    if select.select([bus.fileno()], [], [], 0.05)[0]:
        bus.handle()
while select.select([bus.fileno()], [], [], 0.2)[0]:
    bus.handle()
out = sim.stdout.read()
failed = 0


def check(ok, what):
    global failed
    print(("ok  " if ok else "FAIL") + " " + what)
    failed += 0 if ok else 1


check(sim.returncode == 0 and "7 maps published" in out, "tandem-sim: " + out.strip())
check([m.utime for m in maps] == [1000, 200000, 300000, 400000, 600000, 800000, 1000000],
      "maps at the first 1 ms step, 0.2, 0.3 (the box), 0.4, ... 1.0 s: %s" %
      [m.utime for m in maps])
for m in maps:
    check(m.frame == "world" and m.id == "OcTree" and m.binary == 1 and m.resolution == 0.05 and
          m.num_bytes == len(m.data) and
          bytes(m.data).startswith(b"# Octomap OcTree binary file\n"),
          "map of utime %d: frame %s, id %s, binary %d, resolution %g, %d bytes" %
          (m.utime, m.frame, m.id, m.binary, m.resolution, m.num_bytes))
sizes = [m.num_bytes for m in maps]
check(sizes[0] == sizes[1] and all(s > sizes[0] for s in sizes[2:]),
      "the box adds to the room: %s bytes" % sizes)
print("%d failed" % failed)
sys.exit(1 if failed else 0)
