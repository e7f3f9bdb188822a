#!/bin/sh
# Prints the public API of libgms: every function and every extern object
# declared in the given public headers (comments and typedefs skipped).
for h in "$@"; do
  gcc -fpreprocessed -dD -E -P "$h" 2>/dev/null || cc -fpreprocessed -dD -E -P "$h"
done | grep -v '^ *#' | tr '\n' ' ' | sed 's/;/;\n/g; s/{/{\n/g; s/}/}\n/g' |
  grep -v '^ *typedef' | grep -v 'return ' |
  awk '
    /^ *extern / { if (match($0, /gms_[A-Za-z0-9_]+ *(\[[^]]*\])? *;/)) { s = substr($0, RSTART, RLENGTH); sub(/[ \[;].*/, "", s); print s }; next }
    { line = $0
      while (match(line, /(^|[ *])gms_[A-Za-z0-9_]+ *\(/)) {
        s = substr(line, RSTART, RLENGTH); pre = substr(line, 1, RSTART)
        line = substr(line, RSTART + RLENGTH)
        if (pre ~ /\(\*$/) continue
        sub(/^[ *]/, "", s); sub(/ *\($/, "", s); print s } }' | sort -u
