#!/bin/sh
# Runs the non-linear GetDP peer of chapter 6 (Debian: apt-get install getdp gmsh) on the
# chapter-7 piston with the dense B-H tables under datasets/peers/ch6/bh/ (the same tables
# datasets/params/ch6/getdp_nonlinear.toml gives mrlab) and writes
# datasets/peers/ch6/getdp_nonlinear.csv: per element order and current, the mean |B| over the
# poles on the gap centreline, the flux across one pole, the magnetic energy, the Newton
# iterations and GetDP's solve time. Not run in CI.
# Usage: peers/ch6/run_nl.sh [element size in the device, mm; default 0.1] [orders; default "1 2"]
#        [currents, A; default "0.4 2"]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
h_mm=${1:-0.1}
orders=${2:-"1 2"}
currents=${3:-"0.4 2"}
out=${OUT_CSV:-"$root/datasets/peers/ch6/getdp_nonlinear.csv"}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp "$here/piston.geo" "$here/piston_nl.pro" "$work/"
python3 "$here/bh_pro.py" "$root/datasets/peers/ch6/bh/sae1018_dense.csv" "$root/datasets/peers/ch6/bh/mrf132dg_dense.csv" > "$work/bh.pro"
cd "$work"
h=$(python3 -c "print($h_mm * 1e-3)")
gmsh piston.geo -2 -format msh22 -o piston.msh -setnumber h_dev "$h" > gmsh.log 2>&1
gver=$(gmsh --version 2>&1 | head -1)
dver=$(getdp --version 2>&1 | head -1)
tmp="$out.tmp.$$"
echo "case,order,current_a,h_device_mm,gap_b_poles_t,pole_flux_wb,energy_j,newton_iterations,solve_s,triangles,gmsh_version,getdp_version" > "$tmp"
for order in $orders; do
  for i in $currents; do
    t0=$(date +%s.%N)
    getdp piston_nl.pro -msh piston.msh -setnumber elem_order "$order" -setnumber coil_current "$i" -solve R -pos Po > getdp.log 2>&1
    t1=$(date +%s.%N)
    python3 - "$order" "$i" "$h_mm" "$t0" "$t1" "$gver" "$dver" >> "$tmp" <<'PY'
import math, re, sys
order, cur, h_mm, t0, t1, gver, dver = sys.argv[1:]
rows = [l.split() for l in open("line.txt") if l.strip()]
pole = [float(r[3]) for r in rows if abs(float(r[1])) >= 13e-3 - 1e-12]
p_edge = float(open("psi_coil_edge.txt").read().split()[3])
p_end = float(open("psi_piston_end.txt").read().split()[3])
energy = float(open("energy.txt").read().split()[1])
log = open("getdp.log").read()
m = re.search(r"IterativeLoop converged \((\d+) iterations", log)
if not m:
    sys.exit("GetDP did not report convergence (getdp.log)")
its = int(m.group(1))
with open("piston.msh") as f:
    lines = f.read().split("$Elements")[1].split("$EndElements")[0].split("\n")[2:]
    tris = sum(1 for l in lines if len(l.split()) > 3 and l.split()[1] == "2")
print(f"nonlinear,{order},{cur},{h_mm},{sum(pole) / len(pole):.9g},{2 * math.pi * (p_edge - p_end):.9g},{energy:.9g},{its},{float(t1) - float(t0):.2f},{tris},{gver},{dver}")
PY
  done
done
mv "$tmp" "$out"
cat "$out"
