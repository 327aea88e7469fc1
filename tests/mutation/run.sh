#!/usr/bin/env bash
# The mutation check, run by hand: applies each deliberate bug of mutants.txt to a
# scratch copy of the sources, one at a time, rebuilds and runs the test suite, and
# shows that the suite fails for every one. It gives two scores in one pass: the
# suite without the byte-identity test runs first (a test there that fails names a
# wrong number); a mutant it misses is run against the byte-identity test alone,
# which can only say that a number changed. Prints each mutant as
#   KILLED by TEST                       a test other than the byte-identity one failed,
#                                        and failed again run alone (one that then
#                                        passes failed by chance and is left out)
#   KILLED only by the byte-identity test
#   SURVIVED
# then both scores; exits 1 if any survived the whole suite.
#
#   tests/mutation/run.sh [SCRATCH_DIR] [FIRST [LAST]]   (default: a fresh folder
#                                                        under /tmp; mutants FIRST..LAST)
#
# About a minute per mutant on 2 cores after the first build (a few minutes).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
scratch=${1:-$(mktemp -d "${TMPDIR:-/tmp}/poltrack-mutation.XXXXXX")}
first=${2:-1}
last=${3:-1000000}
identity='ByteIdentity'  # the ctest name of the byte-identity test
jobs=$(nproc 2>/dev/null || echo 2)

echo "mutation: copying the sources to $scratch/src"
mkdir -p "$scratch"
rm -rf "$scratch/src" && mkdir -p "$scratch/src"
(cd "$repo" && git ls-files -z --cached --others --exclude-standard | xargs -0 tar cf - --ignore-failed-read) |
  (cd "$scratch/src" && tar xf -)
# A repository of its own, so the build names a revision as a clone's does.
git -C "$scratch/src" init -q
git -C "$scratch/src" add -A
git -C "$scratch/src" -c user.name=mutation -c user.email=mutation@localhost commit -qm "the sources under test"
cmake -S "$scratch/src" -B "$scratch/build" -DCMAKE_BUILD_TYPE=Release -DPOLTRACK_BENCH=OFF >"$scratch/configure.log"
cmake --build "$scratch/build" -j"$jobs" >"$scratch/build.log"
echo "mutation: the unmutated suite must pass first"
(cd "$scratch/build" && ctest -j"$jobs" >"$scratch/baseline.log") || { echo "the unmutated suite fails: see $scratch/baseline.log"; exit 2; }

# Runs the suite but the tests matching $1, stopping at the first failure, which is
# then run again alone: a test that passes alone failed by chance (a timing test on a
# loaded machine) and is left out for this mutant. Prints the first test that fails
# twice and returns 1; returns 0 if none does.
first_confirmed_failure() {
  local exclude=$1 log=$2 name
  for _ in 1 2 3 4; do
    if (cd "$scratch/build" && ctest -j"$jobs" --stop-on-failure -E "$exclude" >>"$log" 2>&1 </dev/null); then
      return 0
    fi
    name=$(tac "$log" | grep -m1 -E '^[[:space:]]+[0-9]+ - ' | sed -E 's/^[[:space:]]+[0-9]+ - //; s/ \(.*//' || true)
    if [ -z "$name" ] || ! (cd "$scratch/build" && ctest --rerun-failed >>"$log" 2>&1 </dev/null); then
      echo "${name:-a failing test}"
      return 1
    fi
    echo "mutation: $name failed, then passed alone: left out for this mutant" >>"$log"
    exclude="$exclude|^$(printf '%s' "$name" | sed 's/[][\\.*^$()+?{}|]/\\&/g')\$"
  done
  return 0
}

killed=0 identity_only=0 survived=0 n=0 tried=0
while IFS=$'\t' read -r -u 3 file text replacement; do  # fd 3: a test may read stdin
  case $file in '' | '#'*) continue ;; esac
  n=$((n + 1))
  if [ "$n" -lt "$first" ] || [ "$n" -gt "$last" ]; then continue; fi
  tried=$((tried + 1))
  target="$scratch/src/$file"
  count=$(grep -cF -- "$text" "$target" || true)
  if [ "$count" != 1 ]; then
    echo "mutant $n: '$text' occurs $count times in $file (must be once)"
    exit 2
  fi
  cp "$target" "$target.orig"
  python3 - "$target" "$text" "$replacement" <<'PY'
import sys
path, old, new = sys.argv[1:]
s = open(path).read()
open(path, "w").write(s.replace(old, new, 1))
PY
  log="$scratch/mutant-$n.log"
  if ! cmake --build "$scratch/build" -j"$jobs" >"$log" 2>&1; then
    result="KILLED (does not compile)"
    killed=$((killed + 1))
  elif ! killer=$(first_confirmed_failure "^Style\\.|$identity" "$log"); then
    result="KILLED by $killer"
    killed=$((killed + 1))
  elif ! (cd "$scratch/build" && ctest -j"$jobs" -R "$identity" >>"$log" 2>&1); then
    result="KILLED only by the byte-identity test"
    identity_only=$((identity_only + 1))
  else
    result="SURVIVED"
    survived=$((survived + 1))
  fi
  mv "$target.orig" "$target"
  touch "$target"
  printf 'mutant %2d %-40s %s\n' "$n" "$file" "$result"
done 3<"$here/mutants.txt"
cmake --build "$scratch/build" -j"$jobs" >/dev/null
echo "mutation score, whole suite: $((killed + identity_only)) of $tried killed, $survived survived"
echo "mutation score, without the byte-identity test: $killed of $tried killed"
[ "$survived" -eq 0 ]
