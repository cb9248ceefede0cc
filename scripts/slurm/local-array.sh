#!/usr/bin/env bash
# Runs what Slurm would run, without Slurm: every array task of sweep.sbatch as a plain process
# with the array variables set (ids starting at MIN, default 1), then merge.sbatch.
#   scripts/slurm/local-array.sh SHARDS OUT_DIR [fit-damper|magnetics-sweep] [mrlab arguments]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
n="${1:?usage: local-array.sh SHARDS OUT_DIR [fit-damper|magnetics-sweep] [mrlab arguments]}"
out="${2:?}"
shift 2
min="${MIN:-1}"
for (( k = 0; k < n; k++ )); do
    SLURM_ARRAY_TASK_ID=$(( min + k )) SLURM_ARRAY_TASK_MIN="$min" SLURM_ARRAY_TASK_COUNT="$n" SLURM_CPUS_PER_TASK=1 \
        bash "$here/sweep.sbatch" "$out" "$@"
done
bash "$here/merge.sbatch" "$out"
