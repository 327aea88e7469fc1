#!/usr/bin/env bash
# poltrack set-up: installs the Debian packages that are missing, builds in
# Release, then runs the default experiment (`./setup.sh run`), the whole test
# suite through ctest (`./setup.sh test`), or the benchmark suite (`./setup.sh
# bench`: bench/results/<suite>-<machine>.json, machine = POLTRACK_BENCH_MACHINE or
# <nproc>core-<os id><version>, e.g. 2core-debian12). `./setup.sh sanitize` builds
# everything again with clang under AddressSanitizer + UndefinedBehaviorSanitizer
# (build-asan/), runs the whole suite in it, then each fuzz target for
# POLTRACK_FUZZ_SECONDS (default 60) from its seed corpus, then the threading tests
# under ThreadSanitizer (build-tsan/). Idempotent; quick when all is there.
set -euo pipefail
cd "$(dirname "$0")"

mode=${1:-run}
case "$mode" in run|test|build|bench|sanitize) ;; *) echo "usage: $0 [run|test|build|bench|sanitize]" >&2; exit 2 ;; esac

packages=(
  cmake g++ make pkg-config git ca-certificates
  libeigen3-dev libyaml-cpp-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libboost-math-dev librandom123-dev libgtest-dev libtbb-dev libsqlite3-dev libbenchmark-dev
  libnlopt-cxx-dev libsundials-dev libcereal-dev libopenmpi-dev openmpi-bin
  libosmesa6 libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri libpng-dev libfreetype-dev fonts-dejavu-core
  libplplot-dev plplot-driver-cairo
  ffmpeg
  clang-format clang-tidy
  python3-numpy python3-scipy
)

# The sanitizer and fuzzing build needs clang and its runtimes.
[ "$mode" = sanitize ] && packages+=(clang-14 libclang-rt-14-dev dpkg-dev)
# The report's browser tests open it in a real browser, headless.
[ "$mode" = test ] && packages+=(chromium)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get -o DPkg::Lock::Timeout=600 update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get -o DPkg::Lock::Timeout=600 install -y -qq \
    --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc 2>/dev/null || echo 2)

# The sanitizer builds leave the MPI executor out (POLTRACK_MPI=OFF): Open MPI is not
# built for sanitizers: its runtime's leaks at exit come from components it has unloaded
# by then (no module to suppress them by), and in the one run with it LeakSanitizer's
# tracer crashed at the exit of a test process that links it. The Release suite runs the
# MPI tests.
# The suite again under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/),
# then each fuzz target for POLTRACK_FUZZ_SECONDS, two at a time, one per core. The
# sanitizer builds keep line tables only (reports still name file and line; gdb sees no
# variables): full debug info made their compiles about 10% slower, and their links too.
sanitize_address() {
  CC=clang-14 CXX=clang++-14 cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" \
    -DPOLTRACK_SANITIZE=address,undefined -DPOLTRACK_FUZZ=ON -DPOLTRACK_BENCH=OFF -DPOLTRACK_MPI=OFF \
    -DPOLTRACK_WERROR="${POLTRACK_WERROR:-OFF}"
  cmake --build build-asan -j"$jobs"
  (
    # intercept_tls_get_addr=0: clang 14's runtime, tracking the dynamic TLS of the
    # libraries Mesa loads, kept a garbage block ("DTLS 7 at 0x1a97-0x1800002b99") and
    # its leak check crashed at the exit of 3 render tests ("Tracer caught signal 11"),
    # depending on the process's memory layout. Without it the leak check does not scan
    # those libraries' dynamic TLS for pointers: a leak can only be reported more, never
    # less, and poltrack's own code has no dynamic TLS.
    export ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:check_initialization_order=1:intercept_tls_get_addr=0
    export LSAN_OPTIONS="suppressions=$PWD/tests/sanitizers/lsan.supp:print_suppressions=0"
    export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
    # Left to the Release run: checks that do not depend on the build (layering, format,
    # the Python recomputation of the expected outputs) and the runs that repeat there
    # byte for byte what the paper experiment and the unit tests already put under the
    # sanitizers (the compare and drift_sweep experiments, the plugin built against an install,
    # the committed experiments' reruns into copies of their folders, and the folder-lock
    # test, whose holder runs 12 million periods of code the unit tests cover so that four
    # other commands come while it holds the lock: 3.5 s in Release, 105 s here), the
    # report's browser tests (chromium is not built with the sanitizers; the report's
    # own code runs here in the ReportPage tests) and the vector-figure folder test
    # (the ownership check of its files, which other tests run here; 15 s here).
    cd build-asan && ctest --output-on-failure -j"$jobs" --timeout 900 \
      -E '^(Layering\.|Style\.|Outputs\.|Plugins\.ExampleBuildsAndRunsAgainstTheInstall$|CommittedExperiments/ByteIdentity\..*/"(compare|drift_sweep)"$|Experiments/CommittedFolder\.|FolderLock\.ARefusedCommandNeverUnlocksAnothersFolder$|ReportBrowser\.|FigureFormats\.AFolderWithVectorFiguresIsStillPoltracksOwn$)'
  )
  local seconds=${POLTRACK_FUZZ_SECONDS:-60} status=0 other
  tests/fuzz/run.sh build-asan "$seconds" fuzz_config fuzz_trace fuzz_sop_series &
  other=$!
  tests/fuzz/run.sh build-asan "$seconds" fuzz_results_csv fuzz_manifest || status=1
  wait "$other" || status=1
  return "$status"
}

# The tests that run threads (poltrack_threading_tests: the Monte Carlo runner,
# resume, the animation pipeline, concurrent rendering) under ThreadSanitizer
# (build-tsan/), against a oneTBB built with it too (tests/sanitizers/onetbb.sh).
sanitize_thread() {
  tests/sanitizers/onetbb.sh build-tsan/onetbb
  CC=clang-14 CXX=clang++-14 cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -gline-tables-only" \
    -DPOLTRACK_SANITIZE=thread -DPOLTRACK_BENCH=OFF -DPOLTRACK_MPI=OFF -DTBB_DIR="$PWD/build-tsan/onetbb/lib/cmake/TBB" \
    -DPOLTRACK_WERROR="${POLTRACK_WERROR:-OFF}"
  cmake --build build-tsan -j"$jobs" --target poltrack_threading_tests
  (
    export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/sanitizers/tsan.supp"
    cd build-tsan && ctest --output-on-failure -j"$jobs" --timeout 900 -R '^Threads\.'
  )
}

if [ "$mode" = sanitize ]; then
  sanitize_address
  sanitize_thread
  exit 0
fi

# POLTRACK_WERROR=ON (as .ci/run sets it) makes every compiler warning an error.
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPOLTRACK_WERROR="${POLTRACK_WERROR:-OFF}"
if [ "$mode" = run ]; then
  cmake --build build -j"$jobs" --target poltrack   # the tests are not needed to run
elif [ "$mode" = bench ]; then
  cmake --build build -j"$jobs" --target poltrack_benchmarks
else
  cmake --build build -j"$jobs"
fi

# Every bench binary, repetitions for medians, short enough that the suite runs in
# well under 2 minutes on 2 cores. One JSON file per suite and machine.
run_benchmarks() {
  local machine=${POLTRACK_BENCH_MACHINE:-}
  if [ -z "$machine" ]; then
    local id=linux version=""
    if [ -r /etc/os-release ]; then
      id=$(. /etc/os-release && echo "${ID:-linux}")
      version=$(. /etc/os-release && echo "${VERSION_ID:-}")
    fi
    machine="${jobs}core-${id}${version%%.*}"
  fi
  mkdir -p bench/results
  local aggregates=(--benchmark_report_aggregates_only=true)
  suite() {
    local name=$1 binary=$2
    shift 2
    echo "bench: $name -> bench/results/$name-$machine.json"
    "./build/$binary" --benchmark_out="bench/results/$name-$machine.json" --benchmark_out_format=json "$@"
  }
  suite components poltrack_bench_components --benchmark_repetitions=5 --benchmark_min_time=0.05 "${aggregates[@]}"
  suite strategies poltrack_bench_strategies --benchmark_repetitions=5 --benchmark_min_time=0.05 "${aggregates[@]}"
  suite closed_loop poltrack_bench_closed_loop --benchmark_repetitions=5 --benchmark_min_time=0.1 "${aggregates[@]}"
  suite montecarlo poltrack_bench --benchmark_repetitions=3 "${aggregates[@]}"  # 1 s per repetition, in the code
  # The sphere figure only: the MP4 animation benchmark takes minutes (run it by hand).
  suite render poltrack_bench_render --benchmark_filter=BM_RenderSphere --benchmark_repetitions=3 "${aggregates[@]}"
}

case "$mode" in
  bench) run_benchmarks ;;
  run) ./build/poltrack run experiments/paper.yaml --force ;;  # afresh, whatever results/paper holds
  test) cd build && ctest --output-on-failure -j"$jobs" ;;
  build) ;;
esac
