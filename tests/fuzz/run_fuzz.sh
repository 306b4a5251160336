#!/usr/bin/env bash
# Runs one libFuzzer target (ctest's fuzz_<name> and `./sa fuzz`): replays the crash inputs
# kept in its regressions folder, then fuzzes for SA_FUZZ_SECONDS (default 15) from its seeds
# and the corpus earlier runs grew in WORK_DIR. A crash, hang (> 10 s for one input), leak or
# out-of-memory input it finds is copied into the regressions folder (commit it with the fix)
# and the run fails. Prints one line: "fuzz NAME: N executions in S s, ...".
# Usage: run_fuzz.sh BINARY NAME REGRESSIONS_DIR WORK_DIR SEED_DIR...
set -euo pipefail
bin=$1 name=$2 regressions=$3 work=$4
shift 4
seconds=${SA_FUZZ_SECONDS:-15}
limits=(-timeout=10 -rss_limit_mb=2048)
mkdir -p "$work/corpus" "$work/artifacts"

kept=()
[ -d "$regressions" ] && while IFS= read -r -d '' f; do kept+=("$f"); done < <(find "$regressions" -type f ! -name '.*' -print0)
if [ ${#kept[@]} -gt 0 ]; then
  if ! "$bin" "${limits[@]}" "${kept[@]}" >"$work/replay.log" 2>&1; then
    tail -n 60 "$work/replay.log"
    echo "fuzz $name: a kept regression input fails again (log: $work/replay.log)"
    exit 1
  fi
fi

rm -f "$work/artifacts/"*
status=0
start=$SECONDS
"$bin" "${limits[@]}" -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$work/artifacts/" \
  "$work/corpus" "$@" >"$work/fuzz.log" 2>&1 || status=$?
runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/fuzz.log" | tail -n 1)
found=$(find "$work/artifacts" -type f | wc -l)
corpus=$(find "$work/corpus" -type f | wc -l)
echo "fuzz $name: ${runs:-?} executions in $((SECONDS - start)) s, $found crashes, ${#kept[@]} regressions replayed, corpus $corpus inputs"
if [ "$status" -ne 0 ] || [ "$found" -ne 0 ]; then
  mkdir -p "$regressions"
  cp "$work/artifacts/"* "$regressions/" 2>/dev/null || true
  grep -v '^#' "$work/fuzz.log" | tail -n 60
  echo "fuzz $name: failed (exit $status); input kept in $regressions (log: $work/fuzz.log)"
  exit 1
fi
