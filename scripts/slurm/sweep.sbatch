#!/usr/bin/env bash
# One shard of a sweep per array task. Submit with scripts/slurm/submit.sh, or:
#   sbatch --array=1-8 scripts/slurm/sweep.sbatch OUT_DIR [simulate quarter-car arguments...]
#   sbatch --array=1-8 scripts/slurm/sweep.sbatch OUT_DIR fit-damper [fit damper arguments...]
#   sbatch --array=1-8 scripts/slurm/sweep.sbatch OUT_DIR magnetics-sweep [magnetics sweep arguments...]
# Each task writes OUT_DIR/part-<i>-of-<n>.json; scripts/slurm/merge.sbatch merges them.
#SBATCH --job-name=mrlab-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=mrlab-sweep-%A_%a.out
set -euo pipefail
MRLAB="${MRLAB:-mrlab}"
out="${1:?usage: sweep.sbatch OUT_DIR [fit-damper|magnetics-sweep] [mrlab arguments]}"
shift
kind=simulate
case "${1:-}" in
    fit-damper|magnetics-sweep) kind="$1"; shift ;;
esac
: "${SLURM_ARRAY_TASK_ID:?run as a Slurm job array (sbatch --array=1-N)}"
: "${SLURM_ARRAY_TASK_COUNT:?run as a Slurm job array (sbatch --array=1-N)}"
i=$(( SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-1} + 1 ))
mkdir -p "$out"
echo "$kind" > "$out/kind"
part="$out/part-$i-of-$SLURM_ARRAY_TASK_COUNT.json"
# the shard comes from the array variables; threads from the CPUs Slurm gave the task
case "$kind" in
    simulate) "$MRLAB" --quiet simulate quarter-car "$@" --shard slurm --threads "${SLURM_CPUS_PER_TASK:-0}" --out "$part" ;;
    fit-damper) "$MRLAB" --quiet fit damper "$@" --shard slurm --out "$part" ;;
    magnetics-sweep) "$MRLAB" --quiet magnetics sweep "$@" --shard slurm --out "$part" ;;
esac
