#!/bin/sh
# Installs the Debian packages the test suite needs, if they are missing:
# clang-14 and its sanitizer and fuzzer runtimes (ASan+UBSan build,
# libFuzzer), binutils (objcopy for libgms.a's exports, nm for the symbol and
# layer checks), valgrind (make memcheck) and gnuplot (gms plot).  Needs root
# for apt-get; otherwise it only reports.
pkgs="clang-14 libclang-rt-14-dev binutils valgrind gnuplot-nox"
need=""
for p in $pkgs; do dpkg -s "$p" >/dev/null 2>&1 || need="$need $p"; done
[ -z "$need" ] && exit 0
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
  echo "installing:$need"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $need >/dev/null
else
  echo "missing packages:$need (run as root: apt-get install$need)" >&2
  exit 1
fi
