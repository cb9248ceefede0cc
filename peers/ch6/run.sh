#!/bin/sh
# Records the GetDP peer of chapter 6 (Debian: apt-get install getdp gmsh): the linear case in
# datasets/peers/ch6/getdp_result.csv and the non-linear one (the dense B-H tables under
# datasets/peers/ch6/bh/, the same tables datasets/params/ch6/getdp_nonlinear.toml gives mrlab)
# in getdp_nonlinear.csv, both element orders, 0.1 mm in the device (peers/ch6/getdp.py does the
# work). Not run in CI. Usage: peers/ch6/run.sh [linear|nonlinear|both; default both]
set -eu
here=$(cd "$(dirname "$0")" && pwd)
case=${1:-both}
if [ "$case" = linear ] || [ "$case" = both ]; then python3 "$here/getdp.py" linear; fi
if [ "$case" = nonlinear ] || [ "$case" = both ]; then python3 "$here/getdp.py" nonlinear; fi
