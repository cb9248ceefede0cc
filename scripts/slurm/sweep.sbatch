#!/usr/bin/env bash
# One shard of a Monte Carlo sweep per array task. Submit with scripts/slurm/submit.sh, or:
#   sbatch --array=1-8 scripts/slurm/sweep.sbatch OUT_DIR [simulate arguments...]
# Each task writes OUT_DIR/part-<i>-of-<n>.json; scripts/slurm/merge.sbatch merges them.
#SBATCH --job-name=mrlab-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=mrlab-sweep-%A_%a.out
set -euo pipefail
MRLAB="${MRLAB:-mrlab}"
out="${1:?usage: sweep.sbatch OUT_DIR [mrlab simulate quarter-car arguments]}"
shift
: "${SLURM_ARRAY_TASK_ID:?run as a Slurm job array (sbatch --array=1-N)}"
: "${SLURM_ARRAY_TASK_COUNT:?run as a Slurm job array (sbatch --array=1-N)}"
i=$(( SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-1} + 1 ))
mkdir -p "$out"
# the shard comes from the array variables; threads from the CPUs Slurm gave the task
"$MRLAB" --quiet simulate quarter-car "$@" --shard slurm --threads "${SLURM_CPUS_PER_TASK:-0}" \
    --out "$out/part-$i-of-$SLURM_ARRAY_TASK_COUNT.json"
