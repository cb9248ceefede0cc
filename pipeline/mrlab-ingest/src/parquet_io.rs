//! Writing tests to Parquet (zstd, column statistics, units in Arrow field metadata, provenance
//! in file metadata) and reading them back.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use arrow_array::{Array, ArrayRef, Float64Array, StringArray};
use arrow_buffer::ScalarBuffer;
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::arrow_writer::compute_leaves;
use parquet::basic::{Compression, Encoding, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{EnabledStatistics, WriterProperties};
use parquet::schema::types::ColumnPath;
use serde::{Deserialize, Serialize};

use crate::model::{Column, Conditions, Quantity, Test, TestKind};
use crate::{IngestError, Result};

/// Provenance stored in the Parquet file metadata under `mrlab.provenance`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// Test id.
    pub test_id: String,
    /// Kind of test.
    pub kind: TestKind,
    /// Source path as given to `mrlab ingest`.
    pub source_path: String,
    /// SHA-256 of the source file.
    pub source_sha256: String,
    /// Parser that read it.
    pub parser: String,
    /// mrlab-ingest version.
    pub parser_version: String,
    /// Scaling and unit conversions applied.
    pub scaling: Vec<String>,
    /// Detected conditions (SI).
    pub conditions: Conditions,
    /// Source metadata lines.
    pub metadata: Vec<(String, String)>,
    /// First and last source line.
    pub source_lines: (usize, usize),
}

fn perr(path: &Path, e: impl std::fmt::Display) -> IngestError {
    IngestError::Parquet { path: path.to_path_buf(), message: e.to_string() }
}

/// Writes one test to `dest` atomically.
///
/// # Errors
/// Arrow/Parquet encoding or I/O failures; `dest` is then left untouched.
pub fn write_test(dest: &Path, test: &Test, prov: &Provenance, zstd_level: i32, row_group_rows: usize) -> Result<()> {
    let mut fields = Vec::new();
    for c in &test.columns {
        let md: HashMap<String, String> = [
            ("unit", c.unit.clone()),
            ("quantity", c.quantity.stem().to_owned()),
            ("source_name", c.source_name.clone()),
            ("source_unit", c.source_unit.clone()),
            ("scale", format!("{}", c.scale)),
            ("offset", format!("{}", c.offset)),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_owned(), v))
        .collect();
        let has_nan = c.values.iter().any(|v| v.is_nan());
        fields.push(Field::new(&c.name, DataType::Float64, has_nan).with_metadata(md));
    }
    for (name, _) in &test.text_columns {
        let md: HashMap<String, String> = [("unit".to_owned(), "text".to_owned())].into_iter().collect();
        fields.push(Field::new(name, DataType::Utf8, false).with_metadata(md));
    }
    let schema = Arc::new(Schema::new(fields));
    let cond_json = serde_json::to_string(&prov.conditions).map_err(|e| perr(dest, e))?;
    let level = ZstdLevel::try_new(zstd_level).map_err(|e| IngestError::Settings(format!("zstd level {zstd_level}: {e}")))?;
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(level))
        .set_statistics_enabled(EnabledStatistics::Page)
        // measured floats are nearly all distinct: a dictionary only costs time before the
        // writer falls back to plain encoding
        .set_dictionary_enabled(false)
        .set_max_row_group_row_count(Some(row_group_rows.max(1)))
        .set_key_value_metadata(Some(vec![KeyValue::new("mrlab.conditions".to_owned(), cond_json), KeyValue::new("mrlab.test_id".to_owned(), test.id.clone())]))
        .build();
    let props = test.columns.iter().fold(props.into_builder(), |b, c| {
        // measured floats: byte-stream split puts the sign/exponent bytes of all values
        // together, which zstd compresses better and faster than interleaved doubles
        b.set_column_encoding(ColumnPath::from(c.name.as_str()), Encoding::BYTE_STREAM_SPLIT)
    });
    let props = props.build();
    let mut file = mrlab_core::AtomicFile::create(dest)?;
    {
        // ArrowWriter records the Arrow schema (with the unit metadata) in the file; its
        // low-level writers then encode the columns of each row group in parallel.
        let w = ArrowWriter::try_new(file.writer(), schema.clone(), Some(props)).map_err(|e| perr(dest, e))?;
        let (mut fw, factory) = w.into_serialized_writer().map_err(|e| perr(dest, e))?;
        let n = test.n_rows();
        let step = row_group_rows.max(1);
        let groups = n.div_ceil(step).max(1);
        // row groups are encoded on every core (each worker takes the next row group and
        // encodes its columns), then appended in order: no wait for the slowest column of each
        // group. A worker's value buffers are reused across its groups (a fresh allocation per
        // group is a fresh mmap, and page-faulting it in cost as much as the encoding).
        let workers = std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get).min(groups);
        let next = std::sync::atomic::AtomicUsize::new(0);
        type Chunks = Vec<parquet::arrow::arrow_writer::ArrowColumnChunk>;
        let encoded: std::sync::Mutex<Vec<Option<parquet::errors::Result<Chunks>>>> = std::sync::Mutex::new((0..groups).map(|_| None).collect());
        let encode = |g: usize, spare: &mut Vec<Vec<f64>>| -> parquet::errors::Result<Chunks> {
            let start = g * step;
            let len = step.min(n - start);
            let arrays: Vec<ArrayRef> = test
                .columns
                .iter()
                .zip(spare.iter_mut())
                .map(|(c, buf)| {
                    let v = &c.values[start..start + len];
                    let a: ArrayRef = if schema.field_with_name(&c.name).is_ok_and(|f| f.is_nullable()) {
                        Arc::new(v.iter().map(|x| (!x.is_nan()).then_some(*x)).collect::<Float64Array>())
                    } else {
                        let mut b = std::mem::take(buf);
                        b.clear();
                        b.extend_from_slice(v);
                        Arc::new(Float64Array::new(ScalarBuffer::from(b), None))
                    };
                    a
                })
                .chain(test.text_columns.iter().map(|(_, vals)| Arc::new(StringArray::from(vals[start..start + len].to_vec())) as ArrayRef))
                .collect();
            let writers = factory.create_column_writers(g)?;
            let mut chunks = Vec::with_capacity(writers.len());
            for (mut w, (field, arr)) in writers.into_iter().zip(schema.fields().iter().zip(&arrays)) {
                for leaf in compute_leaves(field, arr)? {
                    w.write(&leaf)?;
                }
                chunks.push(w.close()?);
            }
            // take the value buffers back (the writer has let go of them)
            for (a, buf) in arrays.into_iter().zip(spare.iter_mut()) {
                let f = a.as_any().downcast_ref::<Float64Array>().filter(|f| f.nulls().is_none()).cloned();
                drop(a);
                if let Some(f) = f
                    && let Ok(v) = f.into_parts().1.into_inner().into_vec::<f64>()
                {
                    *buf = v;
                }
            }
            Ok(chunks)
        };
        std::thread::scope(|s| {
            for _ in 0..workers {
                s.spawn(|| {
                    let mut spare: Vec<Vec<f64>> = test.columns.iter().map(|_| Vec::new()).collect();
                    loop {
                        let g = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        if g >= groups {
                            break;
                        }
                        let r = encode(g, &mut spare);
                        if let Ok(mut v) = encoded.lock() {
                            v[g] = Some(r);
                        }
                    }
                });
            }
        });
        let encoded = encoded.into_inner().map_err(|_| perr(dest, "an encoder thread panicked"))?;
        for r in encoded {
            let chunks = r.ok_or_else(|| perr(dest, "an encoder thread panicked"))?.map_err(|e| perr(dest, e))?;
            let mut rg = fw.next_row_group().map_err(|e| perr(dest, e))?;
            for c in chunks {
                c.append_to_row_group(&mut rg).map_err(|e| perr(dest, e))?;
            }
            rg.close().map_err(|e| perr(dest, e))?;
        }
        let prov_json = serde_json::to_string(prov).map_err(|e| perr(dest, e))?;
        fw.append_key_value_metadata(KeyValue::new("mrlab.provenance".to_owned(), prov_json));
        fw.close().map_err(|e| perr(dest, e))?;
    }
    file.commit()?;
    Ok(())
}

/// A test read back from Parquet.
#[derive(Debug, Clone, PartialEq)]
pub struct StoredTest {
    /// The columns, kinds and conditions.
    pub test: Test,
    /// The provenance record.
    pub provenance: Provenance,
}

/// Reads a test written by [`write_test`].
///
/// # Errors
/// I/O or decoding failures, or a file without mrlab provenance.
pub fn read_test(path: &Path) -> Result<StoredTest> {
    let file = std::fs::File::open(path).map_err(|e| IngestError::io("reading", path, e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| perr(path, e))?;
    let kv = builder.metadata().file_metadata().key_value_metadata().cloned().unwrap_or_default();
    let prov_text = kv.iter().find(|k| k.key == "mrlab.provenance").and_then(|k| k.value.clone()).ok_or_else(|| perr(path, "no mrlab.provenance metadata (not written by mrlab ingest)"))?;
    let provenance: Provenance = serde_json::from_str(&prov_text).map_err(|e| perr(path, e))?;
    let schema = builder.schema().clone();
    let reader = builder.build().map_err(|e| perr(path, e))?;
    let mut num: Vec<Vec<f64>> = vec![Vec::new(); schema.fields().len()];
    let mut text: Vec<Vec<String>> = vec![Vec::new(); schema.fields().len()];
    for batch in reader {
        let batch = batch.map_err(|e| perr(path, e))?;
        for (i, col) in batch.columns().iter().enumerate() {
            if let Some(a) = col.as_any().downcast_ref::<Float64Array>() {
                num[i].extend((0..a.len()).map(|k| if a.is_null(k) { f64::NAN } else { a.value(k) }));
            } else if let Some(a) = col.as_any().downcast_ref::<StringArray>() {
                text[i].extend((0..a.len()).map(|k| a.value(k).to_owned()));
            }
        }
    }
    let mut columns = Vec::new();
    let mut text_columns = Vec::new();
    for (i, f) in schema.fields().iter().enumerate() {
        let md = f.metadata();
        let get = |k: &str| md.get(k).cloned().unwrap_or_default();
        if f.data_type() == &DataType::Float64 {
            columns.push(Column {
                name: f.name().clone(),
                quantity: quantity_from_stem(&get("quantity")),
                unit: get("unit"),
                source_name: get("source_name"),
                source_unit: get("source_unit"),
                scale: get("scale").parse().unwrap_or(1.0),
                offset: get("offset").parse().unwrap_or(0.0),
                values: std::mem::take(&mut num[i]),
            });
        } else {
            text_columns.push((f.name().clone(), std::mem::take(&mut text[i])));
        }
    }
    let test = Test {
        id: provenance.test_id.clone(),
        kind: provenance.kind,
        columns,
        text_columns,
        conditions: provenance.conditions.clone(),
        metadata: provenance.metadata.clone(),
        scaling: provenance.scaling.clone(),
        source_lines: provenance.source_lines,
    };
    Ok(StoredTest { test, provenance })
}

fn quantity_from_stem(s: &str) -> Quantity {
    use Quantity as Q;
    [
        Q::Time,
        Q::ShearRate,
        Q::ShearStress,
        Q::Viscosity,
        Q::Current,
        Q::Voltage,
        Q::FluxDensity,
        Q::FieldStrength,
        Q::Torque,
        Q::NormalForce,
        Q::Gap,
        Q::Temperature,
        Q::Displacement,
        Q::Velocity,
        Q::Force,
        Q::StorageModulus,
        Q::LossModulus,
        Q::Frequency,
        Q::Strain,
        Q::PointNumber,
    ]
    .into_iter()
    .find(|q| q.stem() == s)
    .unwrap_or(Q::Other)
}
