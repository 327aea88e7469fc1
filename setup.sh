#!/usr/bin/env bash
# poltrack set-up: installs the Debian packages that are missing, builds in
# Release, then runs the default experiment (`./setup.sh run`) or the whole test
# suite through ctest (`./setup.sh test`). Idempotent; quick when all is there.
set -euo pipefail
cd "$(dirname "$0")"

mode=${1:-run}
case "$mode" in run|test|build) ;; *) echo "usage: $0 [run|test|build]" >&2; exit 2 ;; esac

packages=(
  cmake g++ make pkg-config git ca-certificates
  libeigen3-dev libyaml-cpp-dev libcli11-dev libfmt-dev nlohmann-json3-dev
  libboost-math-dev librandom123-dev libgtest-dev libtbb-dev libsqlite3-dev libbenchmark-dev
  libnlopt-cxx-dev
  libosmesa6-dev libpng-dev libfreetype-dev fonts-dejavu-core
  libplplot-dev plplot-driver-cairo
  ffmpeg
)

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
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
if [ "$mode" = run ]; then
  cmake --build build -j"$jobs" --target poltrack   # the tests are not needed to run
else
  cmake --build build -j"$jobs"
fi

case "$mode" in
  run) ./build/poltrack run experiments/paper.yaml --force ;;  # afresh, whatever results/paper holds
  test) cd build && ctest --output-on-failure -j"$jobs" ;;
  build) ;;
esac
