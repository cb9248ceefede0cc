#!/usr/bin/env bash
# Submits a sharded Monte Carlo sweep as a Slurm job array plus a dependent merge job.
#   scripts/slurm/submit.sh SHARDS OUT_DIR [mrlab simulate quarter-car arguments]
# e.g. scripts/slurm/submit.sh 16 sweeps/d20 --controller all --class D --speed 10,20,30 --realisations 400
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
n="${1:?usage: submit.sh SHARDS OUT_DIR [fit-damper|magnetics-sweep] [mrlab arguments]}"
out="${2:?usage: submit.sh SHARDS OUT_DIR [fit-damper|magnetics-sweep] [mrlab arguments]}"
shift 2
array=$(sbatch --parsable --array=1-"$n" "$here/sweep.sbatch" "$out" "$@")
merge=$(sbatch --parsable --dependency=afterok:"${array%%;*}" "$here/merge.sbatch" "$out")
echo "array job $array ($n shards), merge job $merge; result: $out/sweep.json"
