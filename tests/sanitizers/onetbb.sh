#!/usr/bin/env bash
# Builds oneTBB under ThreadSanitizer into PREFIX, from Debian's source package of
# the installed libtbb-dev (same version, same Debian patches). TSan sees only the
# synchronization of instrumented code: with Debian's uninstrumented libtbb every
# hand-over between two pipeline stages would be reported as a data race. Done
# once; a second call with the library in place returns at once.
#
#   tests/sanitizers/onetbb.sh PREFIX      (needs clang-14, dpkg-dev, network access
#                                           to deb.debian.org)
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: $0 PREFIX" >&2; exit 2; }
prefix=$(realpath -m "$1")
[ -f "$prefix/lib/cmake/TBB/TBBConfig.cmake" ] && exit 0

version=$(dpkg-query -W -f='${source:Version}' libtbb-dev)
codename=$(. /etc/os-release && echo "$VERSION_CODENAME")
work="$prefix.work"
rm -rf "$work"
mkdir -p "$work/parts" "$work/lists/partial" "$work/cache/archives/partial"
: >"$work/none.list"
# A private apt state, so that the machine's own sources and lists stay as they are.
cat >"$work/parts/debian-src.sources" <<EOF
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: $codename $codename-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb-src
URIs: http://deb.debian.org/debian-security
Suites: $codename-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
apt=(apt-get -qq -o Dir::Etc::SourceList="$work/none.list" -o Dir::Etc::SourceParts="$work/parts"
  -o Dir::State::Lists="$work/lists" -o Dir::Cache="$work/cache" -o APT::Sandbox::User="$(id -un)")
echo "onetbb: fetching Debian's source of onetbb $version"
"${apt[@]}" update
(cd "$work" && "${apt[@]}" source --download-only "onetbb=$version")
# apt checked the files against the signed index; dpkg-source cannot check the
# uploader's signature without Debian's developer keyring, and says so.
(cd "$work" && dpkg-source -x onetbb_*.dsc src >"$work/extract.log" 2>&1) || { cat "$work/extract.log" >&2; exit 1; }

echo "onetbb: building libtbb with -fsanitize=thread into $prefix"
CC=clang-14 CXX=clang++-14 cmake -S "$work/src" -B "$work/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBB_EXAMPLES=OFF -DTBB_STRICT=OFF -DTBBMALLOC_BUILD=OFF \
  -DTBBMALLOC_PROXY_BUILD=OFF -DTBB_DISABLE_HWLOC_AUTOMATIC_SEARCH=ON -DCMAKE_INSTALL_PREFIX="$prefix" \
  >"$work/configure.log"
cmake --build "$work/build" -j"$(nproc 2>/dev/null || echo 2)" --target tbb >"$work/build.log"
cmake --install "$work/build" >"$work/install.log"
rm -rf "$work"
