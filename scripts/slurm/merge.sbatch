#!/usr/bin/env bash
# Merges the shards written by sweep.sbatch (run after the array: --dependency=afterok:ARRAY_JOB).
#   sbatch --dependency=afterok:1234 scripts/slurm/merge.sbatch OUT_DIR
# Fails (exit 2) when a shard is missing, so an incomplete sweep is never summarised as complete.
#SBATCH --job-name=mrlab-merge
#SBATCH --cpus-per-task=1
#SBATCH --time=00:10:00
#SBATCH --output=mrlab-merge-%j.out
set -euo pipefail
MRLAB="${MRLAB:-mrlab}"
out="${1:?usage: merge.sbatch OUT_DIR}"
if [ "$(cat "$out/kind" 2>/dev/null || echo simulate)" = simulate ]; then
    "$MRLAB" --quiet simulate merge "$out"/part-*-of-*.json --out "$out/sweep.json" --json > "$out/summary.json"
else
    # per-test damper fits or design points: one JSON and its CSV table
    "$MRLAB" --quiet merge "$out"/part-*-of-*.json --out "$out/sweep.json" --csv "$out/sweep.csv" --json > "$out/summary.json"
fi
echo "merged $(ls "$out"/part-*-of-*.json | wc -l) shards into $out/sweep.json"
