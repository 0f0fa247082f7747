#!/usr/bin/env python3
"""tools/make_robots.py reads the robot spec: the shipped one gives the committed files, a
changed number changes them, and a bad spec ends with exit status 2 naming the field.

Usage: test_make_robots_spec.py     exits 0 if every case passes, 1 otherwise (all listed)
"""

import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCRIPT = os.path.join(ROOT, "tools", "make_robots.py")
SPEC = os.path.join(ROOT, "config", "robots", "spec", "robots.yaml")

# (name, text replaced, replacement, exit status, message pattern)
CASES = [
    ("the shipped spec", None, None, 0, r"^$"),
    ("a changed mass", "    mass: 80.0", "    mass: 81.0", 1, r"out of date.*robot_a\.urdf"),
    ("a missing field", "  length: 0.10", "  lenght: 0.10", 2, r"field 'tool\.length' missing"),
    ("an unknown field", "    mass: 10.0 ", "    colour: red\n    mass: 10.0 ", 2,
     r"field 'robot_a\.lift\.colour' is not a field of the spec"),
    ("an unknown section", "\ntool:", "\ntools: {}\ntool:", 2,
     r"field 'tools' is not a field of the spec"),
    ("a bad angle", "roll: pi/4}", "roll: pie}", 2,
     r"field 'robot_b\.mounts\.right\.roll': expected a number or a multiple of pi, got 'pie'"),
    ("not a number", "    bottom: 0.10", "    bottom: [0.10]", 2,
     r"field 'platform\.body\.bottom': expected a finite number"),
    ("not finite", "    bottom: 0.10", "    bottom: .nan", 2,
     r"field 'platform\.body\.bottom': expected a finite number"),
    ("a short sequence", "size: [0.80, 0.60, 0.40]", "size: [0.80, 0.60]", 2,
     r"field 'platform\.body\.size': expected a sequence of 3"),
    ("a wheel with more", "xy: [0.28, 0.24]}", "xy: [0.28, 0.24], z: 1}", 2,
     r"field 'platform\.wheels\.centres\[0\]': only name and xy"),
    ("not YAML", "platform:", "platform: [", 2, r"robots\.yaml: "),
]


def main():
    with open(SPEC, encoding="utf-8") as f:
        spec = f.read()
    failures = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, old, new, status, pattern in CASES:
            path = os.path.join(tmp, "robots.yaml")
            if old is not None and spec.count(old) != 1:
                failures.append("%s: %r is not in the spec once" % (name, old))
                continue
            with open(path, "w", encoding="utf-8") as f:
                f.write(spec if old is None else spec.replace(old, new))
            proc = subprocess.run([sys.executable, SCRIPT, "--check", "--spec", path],
                                  capture_output=True, text=True, timeout=60)
            out = proc.stderr + proc.stdout
            if proc.returncode != status or not re.search(pattern, out, re.DOTALL):
                failures.append("%s: exit status %d (expected %d), output %r (expected %r)"
                                % (name, proc.returncode, status, out[-500:], pattern))
    for f in failures:
        print("FAIL:", f)
    print("%d of %d cases passed" % (len(CASES) - len(failures), len(CASES)))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
