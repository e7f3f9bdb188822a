#!/bin/sh
# Every symbol the library exports must carry the gms_ prefix.
bad=$(nm -g --defined-only "$1" | awk 'NF==3 && $2 ~ /[TDBRC]/ {print $3}' | grep -v '^gms_' || true)
if [ -n "$bad" ]; then echo "exported symbols without the gms_ prefix:"; echo "$bad"; exit 1; fi
echo "symbols: all exported symbols start with gms_"
