#!/usr/bin/env python3
"""Side-by-side table of Tandem's and Pinocchio's kernel timings.

Runs bench_dynamics (Tandem) and bench_pinocchio (Pinocchio) with
  --benchmark_format=json --benchmark_repetitions=N --benchmark_report_aggregates_only=true
pinned to one core with `taskset -c CPU` when taskset is available, or reads JSON files they
wrote before, and prints a markdown table: case, Tandem ns, Pinocchio ns, ratio
Tandem/Pinocchio (medians of the repetitions). A case missing on one side shows '-'; a missing
bench_pinocchio (it is optional) only leaves its column empty.

Usage (from the repository root):
  python3 bench/pinocchio/compare.py
  python3 bench/pinocchio/compare.py --tandem build/release/bench/bench_dynamics \
      --pinocchio build/release/bench/pinocchio/bench_pinocchio --repetitions 5 --cpu 1
  python3 bench/pinocchio/compare.py --tandem tandem.json --pinocchio pinocchio.json

Standard library only, Python 3.8+.
"""

import argparse
import datetime
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DEFAULT_TANDEM = os.path.join(ROOT, "build", "release", "bench", "bench_dynamics")
DEFAULT_PINOCCHIO = os.path.join(ROOT, "build", "release", "bench", "pinocchio", "bench_pinocchio")
TO_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def run_benchmark(binary, repetitions, cpu, bench_filter, min_time):
    cmd = [
        binary,
        "--benchmark_format=json",
        f"--benchmark_repetitions={repetitions}",
        "--benchmark_report_aggregates_only=true",
    ]
    if bench_filter:
        cmd.append(f"--benchmark_filter={bench_filter}")
    if min_time:
        cmd.append(f"--benchmark_min_time={min_time}")
    if cpu is not None and shutil.which("taskset"):
        cmd = ["taskset", "-c", str(cpu)] + cmd
    print("running:", " ".join(cmd), file=sys.stderr)
    out = subprocess.run(cmd, check=True, stdout=subprocess.PIPE, text=True).stdout
    return json.loads(out[out.index("{"):])


def load(source, args):
    """JSON report of one side, or None if the binary or file is absent."""
    if source.endswith(".json"):
        with open(source, encoding="utf-8") as fh:
            return json.load(fh)
    if not (os.path.isfile(source) and os.access(source, os.X_OK)):
        print(f"warning: {source} not found or not executable; its column stays empty",
              file=sys.stderr)
        return None
    return run_benchmark(source, args.repetitions, args.cpu, args.filter, args.min_time)


def medians(report, field):
    """{benchmark name: median time in ns}, in the report's order."""
    if report is None:
        return {}
    runs = {}
    agg = {}
    for b in report.get("benchmarks", []):
        name = b.get("run_name", b["name"])
        t = b[field] * TO_NS[b.get("time_unit", "ns")]
        if b.get("run_type") == "aggregate":
            if b.get("aggregate_name") == "median":
                agg[name] = t
        else:
            runs.setdefault(name, []).append(t)
    out = {}
    for name in list(dict.fromkeys(list(runs) + list(agg))):
        out[name] = agg[name] if name in agg else statistics.median(runs[name])
    return out


def cpu_model():
    try:
        out = subprocess.run(["lscpu"], check=True, stdout=subprocess.PIPE, text=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return platform.processor() or "unknown CPU"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--tandem", default=DEFAULT_TANDEM, help="bench_dynamics binary or JSON file")
    ap.add_argument("--pinocchio", default=DEFAULT_PINOCCHIO,
                    help="bench_pinocchio binary or JSON file")
    ap.add_argument("--repetitions", type=int, default=5)
    ap.add_argument("--cpu", type=int, default=1, help="core to pin to with taskset (-1: none)")
    ap.add_argument("--filter", default="", help="--benchmark_filter regex passed to both")
    ap.add_argument("--min-time", default="", help="--benchmark_min_time passed to both")
    ap.add_argument("--time", choices=["real", "cpu"], default="real",
                    help="real_time or cpu_time of the reports (default real)")
    args = ap.parse_args()
    if args.cpu is not None and args.cpu < 0:
        args.cpu = None
    elif hasattr(os, "sched_getaffinity") and args.cpu not in os.sched_getaffinity(0):
        print(f"warning: core {args.cpu} not available, not pinning", file=sys.stderr)
        args.cpu = None

    field = args.time + "_time"
    tandem = medians(load(args.tandem, args), field)
    pin = medians(load(args.pinocchio, args), field)
    ran = not (args.tandem.endswith(".json") and args.pinocchio.endswith(".json"))

    def ns(t):
        return "-" if t is None else f"{t:.0f}"

    pinned = f"pinned to core {args.cpu}" if args.cpu is not None and shutil.which("taskset") \
        else "not pinned"
    if ran:
        print(f"Machine: {cpu_model()}; {datetime.date.today().isoformat()}; "
              f"median of {args.repetitions} repetitions, {args.time} time, {pinned}.")
    else:
        print(f"From {args.tandem} and {args.pinocchio}; median, {args.time} time.")
    print()
    print("| case | Tandem ns | Pinocchio ns | Tandem/Pinocchio |")
    print("|---|---:|---:|---:|")
    # Group by fixture ("RobotA/Rnea" -> RobotA), fixtures and kernels in order of appearance.
    names = list(dict.fromkeys(list(tandem) + list(pin)))
    fixtures = list(dict.fromkeys(n.split("/")[0] for n in names))
    kernels = list(dict.fromkeys(n.split("/", 1)[-1] for n in names))
    names.sort(key=lambda n: (fixtures.index(n.split("/")[0]), kernels.index(n.split("/", 1)[-1])))
    for name in names:
        t, p = tandem.get(name), pin.get(name)
        ratio = f"{t / p:.2f}" if t is not None and p else "-"
        print(f"| {name} | {ns(t)} | {ns(p)} | {ratio} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
