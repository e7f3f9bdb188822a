#!/bin/sh
# Prints the SHA-256 of every output file of the built-in section-8 run and
# of each example's default run: the reference tests/test_golden.c compares
# with tests/golden/outputs.sha256.  After an intended change of results:
#   sh tools/golden.sh build/gms > tests/golden/outputs.sha256
# usage: golden.sh GMS_BINARY
set -eu
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
root=$(cd "$(dirname "$0")/.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {   # name, then arguments of gms run
  name=$1; shift
  (cd "$tmp" && "$bin" run "$@" --out "$tmp/$name" --quiet >/dev/null 2>"$tmp/$name.err") ||
    { echo "golden: gms run $* failed:" >&2; cat "$tmp/$name.err" >&2; exit 1; }
  for f in states.csv outputs.csv events.log print.txt; do
    printf '%s  %s/%s\n' "$(sha256sum < "$tmp/$name/$f" | cut -d' ' -f1)" "$name" "$f"
  done
}
run builtin
for ex in constellation method_switch tumbling two_body_si undock thrust_arc; do
  run "$ex" "$root/examples/$ex.sim"
done
