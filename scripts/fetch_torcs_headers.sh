#!/usr/bin/env bash
# Fetches the robot-module headers of Debian's TORCS (no binary package ships them) from Debian's
# source package into a cache outside the repository, once. Prints the include directory.
# The headers are GPL-2+ TORCS code: they are never committed.
set -euo pipefail

version=1.3.7+dfsg-5
cache=${BAMDDPG_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/bamddpg}
include_dir=$cache/torcs-headers-$version
if [ -f "$include_dir/.complete" ]; then
  echo "$include_dir"
  exit 0
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir -p "$work/parts" "$work/lists/partial"
# The machine's own Debian sources, as deb-src, in a private apt configuration: nothing under
# /etc or /var is touched and no host name is written here.
found=0
for f in /etc/apt/sources.list.d/*.sources; do
  [ -f "$f" ] || continue
  sed -E 's/^Types:.*/Types: deb-src/' "$f" > "$work/parts/$(basename "$f")"
  found=1
done
if [ "$found" -eq 0 ] && [ -f /etc/apt/sources.list ]; then
  sed -nE 's/^deb (.*)/deb-src \1/p' /etc/apt/sources.list > "$work/sources.list"
fi
apt_opts=(-o "Dir::Etc::SourceParts=$work/parts" -o "Dir::State::Lists=$work/lists"
          -o "Dir::Cache::pkgcache=" -o "Dir::Cache::srcpkgcache=")
if [ -f "$work/sources.list" ]; then
  apt_opts+=(-o "Dir::Etc::SourceList=$work/sources.list")
else
  apt_opts+=(-o "Dir::Etc::SourceList=/dev/null")
fi
echo "fetch_torcs_headers: downloading Debian's torcs $version source package" >&2
apt-get -qq "${apt_opts[@]}" update 2>&1 | grep -v "unsandboxed" >&2 || true
(cd "$work" && apt-get -qq "${apt_opts[@]}" source --download-only "torcs=$version" 2>&1 | grep -v "unsandboxed" >&2 || true)
orig=$(ls "$work"/torcs_*.orig.tar.* 2>/dev/null | head -1 || true)
if [ -z "$orig" ]; then
  echo "fetch_torcs_headers: could not download torcs=$version's source package from the Debian mirror" >&2
  exit 1
fi
top=$( (tar -tf "$orig" 2>/dev/null || true) | head -1 | cut -d/ -f1)  # tar is cut off by head
tar -xf "$orig" -C "$work" --wildcards \
  "$top/src/interfaces/*.h" "$top/src/libs/tgf/tgf.h" "$top/src/libs/robottools/robottools.h" \
  "$top/src/linux/osspec.h" "$top/src/libs/math/*.h"

rm -rf "$include_dir"
mkdir -p "$include_dir/tmath"
cp "$work/$top"/src/interfaces/*.h "$work/$top/src/libs/tgf/tgf.h" "$work/$top/src/libs/robottools/robottools.h" \
   "$work/$top/src/linux/osspec.h" "$include_dir/"
cp "$work/$top"/src/libs/math/*.h "$include_dir/tmath/"
touch "$include_dir/.complete"
echo "$include_dir"
