#!/bin/sh
# Runs the GetDP peer of chapter 6 (Debian: apt-get install getdp gmsh) on the chapter-7 piston
# with linear materials (datasets/params/ch6/getdp_linear.toml states the same case for mrlab)
# and writes datasets/peers/ch6/getdp_result.csv, which reports/ch6.html compares with mrlab's
# solver: the mean |B| on the gap centreline over the two poles, the flux across one pole and
# the magnetic energy, with first- and second-order elements. Not run in CI.
# Usage: peers/ch6/run.sh [element size in the device, mm; default 0.1] [orders; default "1 2"]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
h_mm=${1:-0.1}
orders=${2:-"1 2"}
out="$root/datasets/peers/ch6/getdp_result.csv"
mkdir -p "$(dirname "$out")"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$here/piston.geo" "$here/piston.pro" "$work/"
cd "$work"
h=$(python3 -c "print($h_mm * 1e-3)")
gmsh piston.geo -2 -format msh22 -o piston.msh -setnumber h_dev "$h" > gmsh.log 2>&1
gver=$(gmsh --version 2>&1 | head -1)
dver=$(getdp --version 2>&1 | head -1)
tmp="$out.tmp.$$"
echo "case,order,h_device_mm,gap_b_poles_t,pole_flux_wb,energy_j,triangles,gmsh_version,getdp_version" > "$tmp"
for order in $orders; do
  getdp piston.pro -msh piston.msh -setnumber elem_order "$order" -solve R -pos Po > getdp.log 2>&1
  python3 - "$order" "$h_mm" "$gver" "$dver" >> "$tmp" <<'PY'
import math, sys
order, h_mm, gver, dver = sys.argv[1:]
rows = [l.split() for l in open("line.txt") if l.strip()]
# the two poles: |z| from the coil edge (13 mm) to the piston end (15 mm)
pole = [float(r[3]) for r in rows if abs(float(r[1])) >= 13e-3 - 1e-12]
p_edge = float(open("psi_coil_edge.txt").read().split()[3])
p_end = float(open("psi_piston_end.txt").read().split()[3])
energy = float(open("energy.txt").read().split()[1])
with open("piston.msh") as f:
    lines = f.read().split("$Elements")[1].split("$EndElements")[0].split("\n")[2:]
    tris = sum(1 for l in lines if len(l.split()) > 3 and l.split()[1] == "2")
print(f"linear,{order},{h_mm},{sum(pole) / len(pole):.9g},{2 * math.pi * (p_edge - p_end):.9g},{energy:.9g},{tris},{gver},{dver}")
PY
done
mv "$tmp" "$out"
cat "$out"
