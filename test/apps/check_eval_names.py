#!/usr/bin/env python3
"""tandem eval escapes the names it prints: a URDF whose link and joint names hold quotes, a
backslash and a tab gives JSON lines that parse, with the names as written.

Usage: check_eval_names.py TANDEM test/data/urdf/names_with_quotes.urdf
"""
import json
import subprocess
import sys

tandem, urdf = sys.argv[1], sys.argv[2]
proc = subprocess.run([tandem, "eval", urdf], input="0 0 0 0\n", capture_output=True, text=True,
                      timeout=60)
assert proc.returncode == 0, proc.stderr
lines = [json.loads(line) for line in proc.stdout.splitlines()]
assert lines[0]["joints"] == ['joint\\"1\t'], lines[0]
assert lines[0]["frames"] == ["world", 'link "a"\\b'], lines[0]
assert len(lines) == 2 and len(lines[1]["frames"]) == 2, proc.stdout
print("1 passed, 0 failed")
