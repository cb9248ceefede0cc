"""Peer for the ingest benchmark: Python polars read_csv + write_parquet (zstd) of the same DAQ
export mrlab ingests, with the same scaling. Prints one JSON line with wall time and rows."""
import json, sys, time

import polars as pl

src, dst = sys.argv[1], sys.argv[2]
level = int(sys.argv[3]) if len(sys.argv) > 3 else 3
t0 = time.perf_counter()
# the peer's best settings: typed columns (numbers with leading spaces parse as numbers only
# with a schema), the timestamp and events columns not materialised
df = pl.read_csv(
    src,
    skip_rows=6,
    has_header=True,
    truncate_ragged_lines=True,
    columns=["Sample Number", " CHANNEL0", " CHANNEL1"],
    schema_overrides={"Sample Number": pl.Int64, " CHANNEL0": pl.Float64, " CHANNEL1": pl.Float64},
)
df = df.rename({c: c.strip() for c in df.columns})
first = df["Sample Number"][0]
out = df.select(
    ((pl.col("Sample Number") - first) * 0.001).alias("time_s"),
    (pl.col("CHANNEL0") * 10.0 * 1e-3).alias("displacement_m"),
    (pl.col("CHANNEL1") * 980.665).alias("force_N"),
)
out.write_parquet(dst, compression="zstd", compression_level=level, statistics=True)
print(json.dumps({"tool": "polars", "version": pl.__version__, "rows": out.height, "wall_s": time.perf_counter() - t0}))
