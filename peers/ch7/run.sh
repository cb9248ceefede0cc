#!/bin/sh
# Runs the FreeFEM peer of chapter 7 (Debian: apt-get install freefem++) and writes
# datasets/peers/ch7/freefem_result.csv, which reports/ch7.html compares with mrlab's exact
# solution. Not run in CI. Usage: peers/ch7/run.sh [cells-across-the-gap, default 40]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
n=${1:-40}
out="$root/datasets/peers/ch7/freefem_result.csv"
tmp="$out.tmp.$$"
ver=$(dpkg-query -W -f='${Version}' freefem++ 2>/dev/null || echo unknown)
{
  echo "case,flow_rate_m3_s,triangles,newton_iterations,cells_across_gap,freefem_version"
  for c in flow mixed; do
    line=$(FreeFem++ -nw -v 0 "$here/gap.edp" -case "$c" -n "$n" | grep '^RESULT')
    q=$(echo "$line" | sed 's/.* Q=\([^ ]*\).*/\1/')
    nt=$(echo "$line" | sed 's/.* triangles=\([^ ]*\).*/\1/')
    its=$(echo "$line" | sed 's/.* iterations=\([^ ]*\).*/\1/')
    echo "$c,$q,$nt,$its,$n,$ver"
  done
} > "$tmp"
mv "$tmp" "$out"
cat "$out"
