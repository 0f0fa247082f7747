#!/usr/bin/env python3
"""A command line given bad input ends as it should: no signal, no hang, its exit status and a
message matching a regular expression.

Usage: expect_exit.py STATUS PATTERN [--stdin TEXT | --stdin-file FILE] -- CMD [ARGS...]
PATTERN is searched (re.search, DOTALL) in stderr followed by stdout.
"""
import re
import subprocess
import sys


def main():
    args = sys.argv[1:]
    status, pattern = int(args[0]), args[1]
    stdin = {"input": ""}
    rest = args[2:]
    if rest[:1] == ["--stdin"]:
        stdin, rest = {"input": rest[1]}, rest[2:]
    elif rest[:1] == ["--stdin-file"]:
        stdin, rest = {"stdin": open(rest[1], "rb")}, rest[2:]
    assert rest[:1] == ["--"], __doc__
    cmd = rest[1:]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, errors="replace", timeout=60,
                              **stdin)
    except subprocess.TimeoutExpired:
        print(f"FAIL: {cmd} did not end within 60 s")
        return 1
    out = proc.stderr + proc.stdout
    print(out[-2000:])
    if proc.returncode < 0:
        print(f"FAIL: killed by signal {-proc.returncode}")
        return 1
    if proc.returncode != status:
        print(f"FAIL: exit status {proc.returncode}, expected {status}")
        return 1
    if not re.search(pattern, out, re.DOTALL):
        print(f"FAIL: no match for {pattern!r}")
        return 1
    print("ok")
    return 0


if __name__ == "__main__":
    sys.exit(main())
