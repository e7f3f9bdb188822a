#!/bin/sh
# The layer rules of docs/architecture.md, checked on the built objects:
# every symbol an object of folder A takes from folder B must be an edge the
# table allows (which also rules out cycles), and the folders marked
# "public" include only the public headers (include/gms) and their own.
# usage: check_layers.sh BUILD_DIR [docs/architecture.md]
B=${1:-build}
doc=${2:-docs/architecture.md}
tmp=$(mktemp -d) || exit 1
trap 'rm -rf "$tmp"' EXIT

# the table: | `folder` | may use | headers |   between the two markers
sed -n '/<!-- layers begin -->/,/<!-- layers end -->/p' "$doc" | grep '^| `' |
  awk -F'|' '{ f=$2; u=$3; h=$4; gsub(/[` ]/, "", f); gsub(/`/, "", u); gsub(/ /, "", h);
               print f; n=split(u, a, ","); for (i=1;i<=n;i++) { x=a[i]; gsub(/ /, "", x); if (x != "" && x != "-") print f, x > "/dev/stderr" }
               if (h == "public") print f > "'"$tmp"'/public" }' > "$tmp/folders" 2> "$tmp/allowed"
[ -s "$tmp/folders" ] || { echo "layers: no table in $doc"; exit 1; }
touch "$tmp/public"

# symbols: which folder defines each, which each folder uses
: > "$tmp/def"; : > "$tmp/use"
for f in $(cat "$tmp/folders"); do
  [ -d "$B/$f" ] || continue
  for o in $(find "$B/$f" -maxdepth 1 -name '*.o'); do
    nm --defined-only -g "$o" | awk -v f="$f" 'NF==3 {print $3, f}' >> "$tmp/def"
    nm -u "$o" | awk -v f="$f" -v o="${o#$B/}" '{print $2, f, o}' >> "$tmp/use"
  done
done
for o in $(find "$B/src" -name '*.o'); do
  d=$(dirname "${o#$B/}")
  grep -qx "$d" "$tmp/folders" || echo "layers: $d is not in the table of $doc" >> "$tmp/bad"
done
sort -u -o "$tmp/def" "$tmp/def"
awk 'FNR==NR && FILENAME ~ /allowed$/ { ok[$1" "$2]=1; next }
     FNR==NR { next }
     FILENAME ~ /def$/ { def[$1]=$2; next }
     ($1 in def) && def[$1] != $2 && !ok[$2" "def[$1]] { print "layers: " $3 " (" $2 ") uses " $1 " from " def[$1] ", which the table does not allow" }' \
  "$tmp/allowed" "$tmp/def" "$tmp/use" | sort -u >> "$tmp/bad"

# headers: public folders include only gms/... and headers of their own folder
for f in $(cat "$tmp/public"); do
  [ -d "$f" ] || continue
  for c in "$f"/*.c "$f"/*.h; do
    [ -f "$c" ] || continue
    grep -n '^[[:space:]]*#[[:space:]]*include[[:space:]]*"' "$c" | sed 's/.*"\(.*\)".*/\1/' | while read -r h; do
      case "$h" in gms/*) continue;; esac
      [ -f "$f/$h" ] && continue
      echo "layers: $c includes \"$h\"; $f may include only the public headers (include/gms) and its own"
    done
  done
done >> "$tmp/bad"

if [ -s "$tmp/bad" ]; then cat "$tmp/bad"; exit 1; fi
echo "layers: $(wc -l < "$tmp/folders") folders, $(wc -l < "$tmp/allowed") allowed edges, no violation"
