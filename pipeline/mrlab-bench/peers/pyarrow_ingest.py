"""Peer for the ingest benchmark: pyarrow csv.read_csv + parquet.write_table (zstd) of the same
DAQ export mrlab ingests, with the same scaling. Prints one JSON line with wall time and rows."""
import json, sys, time

import pyarrow as pa
import pyarrow.compute as pc
import pyarrow.csv as csv
import pyarrow.parquet as pq

src, dst = sys.argv[1], sys.argv[2]
level = int(sys.argv[3]) if len(sys.argv) > 3 else 3
t0 = time.perf_counter()
names = ["Sample Number", "Date/Time", "CHANNEL0", "CHANNEL1"]
t = csv.read_csv(
    src,
    read_options=csv.ReadOptions(skip_rows=7, column_names=names),
    parse_options=csv.ParseOptions(invalid_row_handler=lambda row: "skip"),
    convert_options=csv.ConvertOptions(column_types={"Sample Number": pa.int64(), "CHANNEL0": pa.float64(), "CHANNEL1": pa.float64()}, include_columns=["Sample Number", "CHANNEL0", "CHANNEL1"]),
)
s = t["Sample Number"]
first = s[0].as_py()
out = pa.table({
    "time_s": pc.multiply(pc.cast(pc.subtract(s, first), pa.float64()), 0.001),
    "displacement_m": pc.multiply(t["CHANNEL0"], 10.0 * 1e-3),
    "force_N": pc.multiply(t["CHANNEL1"], 980.665),
})
pq.write_table(out, dst, compression="zstd", compression_level=level)
print(json.dumps({"tool": "pyarrow", "version": pa.__version__, "rows": out.num_rows, "wall_s": time.perf_counter() - t0}))
