#!/usr/bin/env bash
# Fuzzes Tandem's readers of outside input (test/fuzz/): builds the fuzz preset (clang, libFuzzer,
# ASan + UBSan; installs clang and libFuzzer as setup.sh does), then runs each harness for SECONDS
# on its corpus, build/fuzz/corpus/NAME (kept between runs, never committed), seeded from the
# build's seed corpus and test/fuzz/regressions/NAME. A run goes on past a finding; the inputs of
# every crash, leak, timeout or out-of-memory land in build/fuzz/findings/NAME/. Prints per
# harness the executions, coverage (cov: edges, ft: features), corpus size and findings; exits 1
# if any harness had a finding.
# Usage: scripts/fuzz.sh [SECONDS [HARNESS...]]   (default 60 s each, every harness)
# Environment: FUZZ_TIMEOUT (s per input, default 5), FUZZ_RSS_MB (default 2048),
#   FUZZ_NO_BUILD=1 (use the build as it is).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
seconds=${1:-60}
if [[ ! $seconds =~ ^[0-9]+$ || $seconds -lt 1 ]]; then
  echo "usage: scripts/fuzz.sh [SECONDS [HARNESS...]]" >&2
  exit 2
fi
shift $(($# > 0 ? 1 : 0))
timeout=${FUZZ_TIMEOUT:-5}
rss_mb=${FUZZ_RSS_MB:-2048}

if [[ -z ${FUZZ_NO_BUILD:-} ]]; then
  scripts/setup.sh --fuzz
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz
fi
build=$root/build/fuzz
list=$build/test/fuzz/harnesses.txt
declare -A seeds_of dict_of
while read -r name seeds dict; do seeds_of[$name]=$seeds dict_of[$name]=$dict; done <"$list"
harnesses=("$@")
((${#harnesses[@]})) || mapfile -t harnesses < <(cut -d' ' -f1 "$list")
for h in "${harnesses[@]}"; do
  [[ -n ${seeds_of[$h]:-} ]] || { echo "fuzz: no harness '$h' (have: ${!seeds_of[*]})" >&2; exit 2; }
done

export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1
export LSAN_OPTIONS=suppressions=$root/test/sanitizer/lsan.supp
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
status=0
printf '%-16s %10s %7s %7s %7s %6s %8s  %s\n' harness execs exec/s cov ft corp findings seconds
for h in "${harnesses[@]}"; do
  corpus=$build/corpus/$h findings=$build/findings/$h log=$build/findings/$h.log
  mkdir -p "$corpus" "$findings"
  inputs=("$build/test/fuzz/seeds/${seeds_of[$h]}")
  [[ -d test/fuzz/regressions/$h ]] && inputs+=("test/fuzz/regressions/$h")
  options=()
  [[ ${dict_of[$h]} != - ]] && options+=(-dict="test/fuzz/${dict_of[$h]}.dict")
  before=$(find "$findings" -type f | sort)
  # One job at a time in a child process (-fork=1), so that a finding is recorded and the run
  # goes on; the seeds and regressions are read, new inputs go to the corpus.
  start=$SECONDS
  "$build/test/fuzz/fuzz_$h" -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
    -max_total_time="$seconds" -timeout="$timeout" -rss_limit_mb="$rss_mb" \
    -artifact_prefix="$findings/" "${options[@]}" "$corpus" "${inputs[@]}" \
    </dev/null >"$log" 2>&1 || true
  new=$(comm -13 <(echo "$before") <(find "$findings" -type f | sort))
  found=$(grep -c . <<<"$new" || true)
  # The parent's last status line: "#EXECS: cov: C ft: F corp: N exec/s R ..."
  last=$(grep -E '^#[0-9]+: cov: ' "$log" | tail -1 || true)
  read -r execs cov ft corp rate < <(sed -E 's/^#([0-9]+): cov: ([0-9]+) ft: ([0-9]+) corp: ([0-9]+) exec\/s:? ([0-9]+).*/\1 \2 \3 \4 \5/' <<<"${last:-#0: cov: 0 ft: 0 corp: 0 exec/s 0}")
  printf '%-16s %10s %7s %7s %7s %6s %8s  %s\n' "$h" "$execs" "$rate" "$cov" "$ft" "$corp" \
    "$found" $((SECONDS - start))
  if ((found)); then
    status=1
    sed 's/^/  /' <<<"$new"
    echo "  (log: $log)"
  fi
done
exit $status
