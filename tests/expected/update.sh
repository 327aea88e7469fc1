#!/usr/bin/env bash
# Regenerates the byte-identity test's expected files (tests/test_byte_identity.cpp)
# from the committed experiments with the current build. Run it only in a commit
# that changes results on purpose, and regenerate results/ in the same commit.
set -euo pipefail
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
for e in paper compare drift_sweep; do
  ./build/poltrack run "experiments/$e.yaml" --out "$tmp/$e" --quiet > /dev/null
  rm -rf "tests/expected/$e"
  mkdir -p "tests/expected/$e"
  dest="$PWD/tests/expected/$e"
  (cd "$tmp/$e" && find . -name '*.csv' -not -path './figures/*' -exec cp --parents {} "$dest" \;)
done
echo "tests/expected regenerated"
