#!/bin/sh
# Runs every test program in $1/tests and prints one closing line with the totals.
B=${1:-build}
GMS_BIN=$(cd "$(dirname "$B/gms")" && pwd)/gms; export GMS_BIN
GMS_ROOT=$(pwd); export GMS_ROOT
pass=0; fail=0; bad=""
for t in "$B"/tests/test_*; do
  case "$t" in *.o|*.d) continue;; esac
  [ -x "$t" ] || continue
  out=$("$t" 2>"$t.err"); rc=$?
  line=$(printf '%s\n' "$out" | grep -E '^[0-9]+ passed, [0-9]+ failed$' | tail -n 1)
  p=$(printf '%s' "$line" | sed -E 's/^([0-9]+) passed.*/\1/'); f=$(printf '%s' "$line" | sed -E 's/.* ([0-9]+) failed$/\1/')
  [ -n "$p" ] || { p=0; f=1; }
  if [ "$rc" -ne 0 ] && [ "$f" -eq 0 ]; then f=1; fi
  printf '%-40s %s passed, %s failed\n' "$(basename "$t")" "$p" "$f"
  grep -h '^test_[a-z_]*: SKIPPED' "$t.err" 2>/dev/null | sed 's/^/    /'
  if [ "$f" -ne 0 ]; then bad="$bad $(basename "$t")"; sed 's/^/    /' "$t.err" | head -n 40; fi
  pass=$((pass + p)); fail=$((fail + f))
done
[ -z "$bad" ] || echo "failing:$bad"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
