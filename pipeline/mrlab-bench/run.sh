#!/usr/bin/env bash
# `make bench`: every benchmark side by side with its Python peer, in one run, on this machine.
# Prints a table and writes target/bench/results.json (figures quoted in the README).
#
# Needs: python3 with polars, pyarrow and pandas (ingest peers), scipy, statsmodels, pyswarms and numba
# (analysis peers). The script installs missing peers with pip into a private virtualenv under
# target/bench/venv.
set -euo pipefail
cd "$(dirname "$0")/../.."
TARGET="${CARGO_TARGET_DIR:-$PWD/target}"
BIN="${MRLAB_BIN:-$TARGET/release/mrlab}"
OUT="$TARGET/bench"
mkdir -p "$OUT"
VENV="$OUT/venv"
if [ ! -x "$VENV/bin/python" ]; then
    python3 -m venv "$VENV"
fi
"$VENV/bin/python" -c "import pandas, polars, pyarrow, statsmodels, scipy, pyswarms, numba" 2>/dev/null || "$VENV/bin/pip" install -q pandas polars pyarrow statsmodels scipy pyswarms numba
PY="$VENV/bin/python"
cargo build --release -p mrlab-bench >/dev/null

SIZE_MIB="${MRLAB_BENCH_MIB:-1024}"
DATA="$OUT/daq_${SIZE_MIB}mib.txt"
[ -f "$DATA" ] || "$TARGET/release/gen-daq" "$DATA" "$SIZE_MIB"
BYTES=$(stat -c %s "$DATA")
RUNS="${MRLAB_BENCH_RUNS:-3}"

# one timed run: CMD... -> "wall_s peak_kb"
timed() {
    /usr/bin/time -o "$OUT/time.txt" -f "%e %M" "$@" > /dev/null 2> "$OUT/stderr.txt"
    tail -1 "$OUT/time.txt"
}
run_mrlab() { rm -rf "$OUT/ingest_mrlab"; timed "$BIN" ingest "$DATA" --out "$OUT/ingest_mrlab" --quiet --channel CHANNEL0=displacement:mm:10 --channel CHANNEL1=force:N:980.665; }
run_polars() { timed "$PY" pipeline/mrlab-bench/peers/polars_ingest.py "$DATA" "$OUT/ingest_polars.parquet" 3; }
run_pyarrow() { timed "$PY" pipeline/mrlab-bench/peers/pyarrow_ingest.py "$DATA" "$OUT/ingest_pyarrow.parquet" 3; }
run_pandas() { timed "$PY" pipeline/mrlab-bench/peers/pandas_ingest.py "$DATA" "$OUT/ingest_pandas.parquet" 3; }

echo "ingest benchmark: $(basename "$DATA") ($BYTES bytes), $RUNS interleaved rounds (each round runs every tool once, so a slow spell of a shared machine hits all of them)"
cat "$DATA" > /dev/null
: > "$OUT/ingest_rounds.txt"
for r in $(seq "$RUNS"); do
    line="$r"
    for t in mrlab polars pyarrow pandas; do
        line="$line $t $(run_$t)"
    done
    echo "$line" >> "$OUT/ingest_rounds.txt"
done
# the outputs hold the same numbers: polars reads mrlab's file (byte-stream-split doubles) and
# compares it with its own, column by column
"$PY" - "$OUT/ingest_mrlab/$(basename "${DATA%.txt}").parquet" "$OUT/ingest_polars.parquet" <<'PY'
import sys
import polars as pl
a, b = pl.read_parquet(sys.argv[1]), pl.read_parquet(sys.argv[2])
assert a.height == b.height, (a.height, b.height)
for c in ["time_s", "displacement_m", "force_N"]:
    d = (a[c] - b[c]).abs().max()
    scale = b[c].abs().max()
    assert d <= 1e-12 * max(scale, 1.0), (c, d)
print(f"outputs agree: {a.height} rows, time_s/displacement_m/force_N within 1e-12 relative (polars reads mrlab's Parquet)")
PY
"$PY" - "$BYTES" "$OUT/ingest_rounds.txt" "$OUT/results.json" <<'PY'
import json, statistics, sys
b, rounds_file, out = int(sys.argv[1]), sys.argv[2], sys.argv[3]
rounds = []
for line in open(rounds_file):
    f = line.split()
    rounds.append({f[i]: (float(f[i + 1]), float(f[i + 2])) for i in range(1, len(f), 3)})
names = {"mrlab": "mrlab ingest (DAQ -> Parquet, sha256, zstd 3)", "polars": "polars read_csv + write_parquet (zstd 3)",
         "pyarrow": "pyarrow csv.read_csv + write_table (zstd 3)", "pandas": "pandas read_csv + to_parquet (pyarrow, zstd 3)"}
mb = b / 1e6
best = {t: min(r[t][0] for r in rounds) for t in names}
peak = {t: max(r[t][1] for r in rounds) for t in names}
ratio = {t: statistics.median(r[t][0] / r["mrlab"][0] for r in rounds) for t in names}
print(f"{'tool':<50} {'best s':>8} {'MB/s':>8} {'peak MB':>9} {'peak/file':>9} {'median ratio':>13}")
for t, name in names.items():
    print(f"{name:<50} {best[t]:>8.2f} {mb / best[t]:>8.0f} {peak[t] / 1e3:>9.0f} {peak[t] * 1e3 / b:>9.2f} {ratio[t]:>13.2f}")
print(f"mrlab faster than polars {ratio['polars']:.2f}x (median of per-round ratios; best-of ratio {best['polars'] / best['mrlab']:.2f}x; target 1.5x), "
      f"pyarrow {ratio['pyarrow']:.2f}x, pandas {ratio['pandas']:.2f}x; peak memory mrlab = {peak['mrlab'] * 1e3 / b:.2f} x file size (target <= 1)")
res = {}
try:
    res = json.load(open(out))
except Exception:
    pass
res["ingest"] = {"file_bytes": b, "rounds": rounds, "best_wall_s": best, "peak_kb": peak, "median_ratio": ratio,
                 "mrlab_peak_over_file": peak["mrlab"] * 1e3 / b}
json.dump(res, open(out, "w"), indent=1)
PY

echo
echo "analysis benchmarks (median wall time per call, same workload in both)"
cargo bench -p mrlab-bench --bench peers 2>/dev/null | grep '^{' > "$OUT/rust.jsonl"
"$PY" pipeline/mrlab-bench/peers/peers.py "$PWD" 2>/dev/null | grep '^{' > "$OUT/python.jsonl"
"$PY" - "$OUT/rust.jsonl" "$OUT/python.jsonl" "$OUT/results.json" <<'PY'
import json, sys
rust = {j["case"]: j for j in map(json.loads, open(sys.argv[1]))}
py = {j["case"]: j for j in map(json.loads, open(sys.argv[2]))}
names = {"doe_quadratic_anova_27": "quadratic fit + type-III ANOVA, 27 runs (statsmodels ols + anova_lm)",
         "flow_bingham_50": "Bingham fit, 50 points (scipy curve_fit)",
         "flow_hb_50": "Herschel-Bulkley fit, 50 points (scipy curve_fit)",
         "pso_100x1000_table46": "PSO 100 x 1000 on Table 4.6 shear stress (pyswarms)",
         "quarter_fuzzy_100s_1khz": "quarter car + fuzzy MR damper, 100 s at 1 kHz (scipy solve_ivp RK45)",
         "spencer_10s_10khz": "Spencer MR damper model, 10 s record at 10 kHz (scipy solve_ivp RK45)",
         "bw_identify_per_test": "Bouc-Wen identification, global + local, 6 cycles at 1 kHz (scipy differential_evolution + least_squares)"}
res = json.load(open(sys.argv[3]))
res["analysis"] = {}
print(f"{'case':<78} {'mrlab':>12} {'python':>12} {'speed-up':>9}")
for k, name in names.items():
    r, p = rust[k], py[k]
    extra = {kk: (r.get(kk), p.get(kk)) for kk in r if kk not in ("case", "median_s")}
    print(f"{name:<78} {r['median_s']*1e6:>10.1f}us {p['median_s']*1e6:>10.1f}us {p['median_s']/r['median_s']:>8.1f}x  {extra}")
    res["analysis"][k] = {"mrlab_s": r["median_s"], "python_s": p["median_s"], "speedup": p["median_s"] / r["median_s"], "values": extra}
mc = rust.get("mc_1000x2_10s")
if mc:
    print(f"Monte Carlo, 1000 realisations x (passive, fuzzy) x 10 s at 1 kHz: 1 thread {mc['median_s']:.2f} s, 2 threads {mc['median_2_threads_s']:.2f} s, scaling {mc['scaling_1_to_2']:.2f}x on {mc['cores']} cores")
    res["monte_carlo"] = mc
fs = rust.get("flow_sweep_75x5")
if fs:
    print(f"chapter 7 gap-flow sweep, 75 cases (3 dampers x 0.1-0.5 A x 1-3 Hz) x 5 cycles x 400 samples: {fs['median_s']:.2f} s (the thesis's 3-D CFD: hours per case)")
    res["flow_sweep"] = fs
ms = rust.get("magnetostatic_solve_20k")
if ms:
    print(f"chapter 6 magnetostatics: one non-linear solve on {ms['elements']} triangles {ms['median_s']:.3f} s ({ms.get('newton_iterations')} Newton iterations)")
    res["magnetostatic_solve"] = ms
doe = rust.get("doe_27_points_model3")
if doe:
    print(f"chapter 6 magnetostatics: Table 6.5's {doe['runs']} design points on model 3, one thread: {doe['median_s']:.1f} s, {doe.get('newton_iterations')} Newton iterations in all (the thesis: an ANSYS DesignXplorer run)")
    res["doe_27"] = doe
json.dump(res, open(sys.argv[3], "w"), indent=1)
PY

echo
echo "hard identification (issue 22): command-dependent Spencer, 11 parameters + eta, on a 37 000-sample random record"
echo "at 3 kHz (Spencer et al. 1997's damper, 10 N noise); mrlab searches on one core and simulates the local"
echo "fit's Jacobian columns on every core, scipy runs on one core; target <= 30 s at the noise floor"
cargo bench -p mrlab-bench --bench identify 2>/dev/null | grep '^{' > "$OUT/identify_rust.jsonl"
OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 NUMBA_NUM_THREADS=1 \
    "$PY" pipeline/mrlab-bench/peers/spencer1997_identify.py "$PWD" | grep '^{' > "$OUT/identify_python.jsonl"
"$PY" - "$OUT/identify_rust.jsonl" "$OUT/identify_python.jsonl" "$OUT/results.json" <<'PY'
import json, sys
r = json.loads(open(sys.argv[1]).readline())
p = json.loads(open(sys.argv[2]).readline())
print(f"{'':<44} {'wall s':>8} {'NRMSE':>8} {'2nd rec NRMSE':>14} {'2nd RMSE/noise':>15} {'evaluations':>12} "
      f"{'1 sim ms':>9}")
for name, j in [("mrlab identify (PSO + LM, variable projection)", r),
                ("scipy differential_evolution + least_squares", p)]:
    print(f"{name:<44} {j['median_s']:>8.1f} {j['nrmse']:>8.4f} {j['test_nrmse']:>14.4f} "
          f"{j['test_rmse_over_noise']:>15.3f} {j['evaluations']:>12} {j['simulate_s'] * 1e3:>9.1f}")
print(f"noise floor (the published model on the same record): NRMSE {r['published_nrmse']:.4f}")
print(f"speed-up {p['median_s'] / r['median_s']:.2f}x (scipy's time over mrlab's); mrlab within the 30 s target "
      f"at the noise floor: {r['median_s'] <= 30.0 and r['nrmse'] <= 1.05 * r['published_nrmse']}")
res = json.load(open(sys.argv[3]))
res["identify_spencer1997"] = {"mrlab": r, "scipy": p, "speedup": p["median_s"] / r["median_s"]}
json.dump(res, open(sys.argv[3], "w"), indent=1)
PY

echo
echo "chapter 6 magnetostatics against GetDP (same non-linear case, same element size and order, this run)"
if command -v getdp > /dev/null && command -v gmsh > /dev/null; then
    "$PY" pipeline/mrlab-bench/peers/getdp_bench.py "$PWD" "$BIN" 0.4 | tee "$OUT/getdp.txt"
    "$PY" - "$OUT/getdp.txt" "$OUT/results.json" <<'PY'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1]) if l.startswith("{")]
res = json.load(open(sys.argv[2]))
res["magnetostatics_vs_getdp"] = {"runs": [r for r in rows if r["case"] == "magnetostatics_vs_getdp"], "summary": [r for r in rows if r["case"] == "magnetostatics_equal_accuracy"]}
json.dump(res, open(sys.argv[2], "w"), indent=1)
PY
else
    echo "GetDP or Gmsh not installed (Debian: apt-get install getdp gmsh): comparison skipped"
fi
