#!/usr/bin/env bash
# Runs every libFuzzer target of tests/fuzz/ for a bounded time (CI).
#
#   tests/fuzz/run.sh BUILD_DIR SECONDS [TARGET...]
#
# BUILD_DIR is a build with -DPOLTRACK_FUZZ=ON (tests/fuzz/CMakeLists.txt). Each
# target first replays its known findings (regressions/<target>/*, which must no
# longer fail), then fuzzes for SECONDS starting from a scratch copy of its seed
# corpus (corpus/<target>/, never modified) and its dictionary (<target>.dict).
# Prints the executions per target. Exits 1 if any target crashed, leaked, timed out
# (-timeout=10 s per input), ran out of memory (-rss_limit_mb=2048) or failed a
# regression; the failing inputs are kept in ARTIFACTS_DIR/<target>/ (default:
# BUILD_DIR/fuzz-artifacts; it is printed). Environment:
#   FUZZ_ARTIFACTS_DIR   where failing inputs go
#   FUZZ_SKIP_REGRESSIONS=1  do not replay regressions/ (e.g. while they are unfixed)
#   FUZZ_TMPDIR          where the targets write their input files (default /dev/shm)
# Targets run one after another, each on one core.
set -u -o pipefail

usage() {
  echo "usage: $0 BUILD_DIR SECONDS [TARGET...]" >&2
  exit 2
}
[ $# -ge 2 ] || usage
build_dir=$(cd "$1" && pwd) || usage
seconds=$2
shift 2
case $seconds in '' | *[!0-9]*) usage ;; esac

here=$(cd "$(dirname "$0")" && pwd)
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_config fuzz_trace fuzz_results_csv fuzz_manifest fuzz_sop_series)
artifacts=${FUZZ_ARTIFACTS_DIR:-$build_dir/fuzz-artifacts}
scratch=$(mktemp -d "${TMPDIR:-/tmp}/poltrack-fuzz-run.XXXXXX")
trap 'rm -rf "$scratch"' EXIT

# The targets write each input to a file of their own under $TMPDIR: a RAM disk is
# about three times faster than /tmp on a disk (FUZZ_TMPDIR overrides).
fuzz_tmp=${FUZZ_TMPDIR:-}
if [ -z "$fuzz_tmp" ]; then
  fuzz_tmp=${TMPDIR:-/tmp}
  [ -d /dev/shm ] && [ -w /dev/shm ] && fuzz_tmp=/dev/shm
fi
# One folder for this run (a crashed target leaves its files behind), removed at the end.
fuzz_tmp=$(mktemp -d "$fuzz_tmp/poltrack-fuzz.XXXXXX") || exit 2
trap 'rm -rf "$scratch" "$fuzz_tmp"' EXIT

# Sanitizer reports are findings: stop at the first, with a stack.
export ASAN_OPTIONS=${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:symbolize=1:allocator_may_return_null=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1:symbolize=1}

failed=()
summary=()
for t in "${targets[@]}"; do
  bin=$build_dir/tests/fuzz/$t
  if [ ! -x "$bin" ]; then
    echo "== $t: $bin not built" >&2
    failed+=("$t (not built)")
    continue
  fi
  out=$artifacts/$t
  mkdir -p "$out"
  log=$out/fuzz.log

  # 1. Known findings must be fixed (each input once; a crash exits non-zero).
  if [ "${FUZZ_SKIP_REGRESSIONS:-0}" != 1 ] && [ -d "$here/regressions/$t" ]; then
    for f in "$here/regressions/$t"/*; do
      [ -f "$f" ] || continue
      if ! TMPDIR=$fuzz_tmp timeout --signal=KILL 120 "$bin" -timeout=10 -rss_limit_mb=2048 "$f" >"$out/regression-$(basename "$f").log" 2>&1; then
        cp "$f" "$out/regression-$(basename "$f")"
        echo "== $t: regression $(basename "$f") still fails (log: $out/regression-$(basename "$f").log)"
        failed+=("$t (regression $(basename "$f"))")
      fi
    done
  fi

  # 2. Fuzz from a scratch copy of the seeds; new inputs go there, not to corpus/.
  corpus=$scratch/$t
  mkdir -p "$corpus"
  if [ -d "$here/corpus/$t" ]; then cp "$here/corpus/$t"/* "$corpus"/ 2>/dev/null || true; fi
  args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 -max_len=65536
        -print_final_stats=1 -artifact_prefix="$out/")
  [ -f "$here/$t.dict" ] && args+=(-dict="$here/$t.dict")
  stamp=$scratch/$t.stamp
  touch "$stamp"
  echo "== $t: fuzzing for ${seconds}s (log: $log)"
  # A hard stop in case the fuzzer itself wedges (it enforces -max_total_time itself).
  TMPDIR=$fuzz_tmp timeout --signal=KILL $((seconds + 120)) "$bin" "${args[@]}" "$corpus" >"$log" 2>&1
  rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  found=$(find "$out" -maxdepth 1 -type f \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) \
            -newer "$stamp" | head -5 | tr '\n' ' ')
  line="$t: ${execs:-?} executions (${rate:-?}/s), corpus $(find "$corpus" -type f | wc -l) inputs"
  if [ $rc -ne 0 ] || [ -n "$found" ]; then
    line="$line: FAILED (exit $rc) ${found:+input: $found}"
    failed+=("$t")
    [ $rc -eq 137 ] && echo "    killed after $((seconds + 120)) s: the fuzzer wedged (a timeout handler blocked in a sanitizer lock?); the last input's bytes are in the log"
    grep -m1 -E '^(==[0-9]+== ?ERROR|SUMMARY|terminate called|.*runtime error:|.*Timeout|.*out-of-memory)' "$log" | sed 's/^/    /'
  fi
  echo "$line"
  summary+=("$line")
done

echo
echo "fuzzing summary (${seconds}s per target; artifacts in $artifacts):"
printf '  %s\n' "${summary[@]}"
if [ ${#failed[@]} -gt 0 ]; then
  echo "FAILED: ${failed[*]}"
  exit 1
fi
echo "no findings"
