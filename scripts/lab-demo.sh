#!/usr/bin/env bash
# Assembles the demonstration lab folder of `make lab` from the real external datasets:
# the Saberi MR-fluid flow curves, the 30 preprocessed Quiroz damper-rig tests, and the raw
# DAQ record with the sidecar that names its channels (datasets/rig/ME5mm3Hz.toml); the lab
# low-passes the raw record with the authors' declared filter so that one model describes all.
# Usage: scripts/lab-demo.sh DEST   (DEST is replaced)
set -euo pipefail
cd "$(dirname "$0")/.."
dest="${1:?usage: scripts/lab-demo.sh DEST}"
shared=../shared/data
if [ ! -d "$shared/quiroz-mr-damper" ] || [ ! -f "$shared/saberi-mr-flowcurves/flowcurves.csv" ]; then
    echo "lab-demo: $shared is not present; run \`make lab DATA=your-folder\` on your own files" >&2
    exit 2
fi
rm -rf "$dest"
mkdir -p "$dest/rheometer" "$dest/rig/raw"
cp "$shared/saberi-mr-flowcurves/flowcurves.csv" "$dest/rheometer/"
cp "$shared"/quiroz-mr-damper/preprocessed/*.txt "$dest/rig/"
# the folder's sidecar: the authors' moving average (34 ms) and their velocity column, as the
# catalog declares them for these files (datasets/rig/quiroz-preprocessed.toml)
cp datasets/rig/quiroz-preprocessed.toml "$dest/rig.toml"
cp "$shared/quiroz-mr-damper/raw/ME5mm3Hz.txt" datasets/rig/ME5mm3Hz.toml "$dest/rig/raw/"
echo "lab-demo: $(find "$dest" -type f | wc -l) files in $dest"
