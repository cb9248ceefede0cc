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

/// The Arrow schema (units and scaling in each field's metadata) and the writer settings of a
/// test's file: zstd, page statistics, no dictionary, float columns in BYTE_STREAM_SPLIT, the
/// conditions and test id in the file metadata (the provenance is added at close).
#[allow(clippy::too_many_arguments)] // the columns, their null flags, text columns, conditions, id and two settings
fn schema_and_props(
    dest: &Path,
    columns: &[Column],
    nullable: &[bool],
    text_columns: &[&str],
    conditions: &Conditions,
    id: &str,
    zstd_level: i32,
    row_group_rows: usize,
) -> Result<(Arc<Schema>, WriterProperties)> {
    let mut fields = Vec::new();
    for (c, &null) in columns.iter().zip(nullable) {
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
        fields.push(Field::new(&c.name, DataType::Float64, null).with_metadata(md));
    }
    for name in text_columns {
        let md: HashMap<String, String> = [("unit".to_owned(), "text".to_owned())].into_iter().collect();
        fields.push(Field::new(*name, DataType::Utf8, false).with_metadata(md));
    }
    let schema = Arc::new(Schema::new(fields));
    let cond_json = serde_json::to_string(conditions).map_err(|e| perr(dest, e))?;
    let level =
        ZstdLevel::try_new(zstd_level).map_err(|e| IngestError::Settings(format!("zstd level {zstd_level}: {e}")))?;
    let props = WriterProperties::builder()
        .set_compression(Compression::ZSTD(level))
        .set_statistics_enabled(EnabledStatistics::Page)
        // measured floats are nearly all distinct: a dictionary only costs time before the
        // writer falls back to plain encoding
        .set_dictionary_enabled(false)
        .set_max_row_group_row_count(Some(row_group_rows.max(1)))
        .set_key_value_metadata(Some(vec![
            KeyValue::new("mrlab.conditions".to_owned(), cond_json),
            KeyValue::new("mrlab.test_id".to_owned(), id.to_owned()),
        ]));
    // measured floats: byte-stream split puts the sign/exponent bytes of all values together,
    // which zstd compresses better and faster than interleaved doubles
    let props = columns
        .iter()
        .fold(props, |b, c| b.set_column_encoding(ColumnPath::from(c.name.as_str()), Encoding::BYTE_STREAM_SPLIT));
    Ok((schema, props.build()))
}

type Chunks = Vec<parquet::arrow::arrow_writer::ArrowColumnChunk>;

/// An encoded row group: its number, its column chunks, and its value buffers back.
type Encoded = (usize, parquet::errors::Result<Chunks>, Vec<Vec<f64>>);

/// Encodes one row group of float columns (owned values, no nulls) and hands the value
/// buffers back for reuse.
fn encode_owned(
    factory: &parquet::arrow::arrow_writer::ArrowRowGroupWriterFactory,
    schema: &Schema,
    g: usize,
    cols: Vec<Vec<f64>>,
) -> (parquet::errors::Result<Chunks>, Vec<Vec<f64>>) {
    let arrays: Vec<ArrayRef> =
        cols.into_iter().map(|v| Arc::new(Float64Array::new(ScalarBuffer::from(v), None)) as ArrayRef).collect();
    let r = encode_row_group(factory, schema, g, &arrays);
    (r, arrays.into_iter().filter_map(reclaim).collect())
}

/// Encodes the columns of row group `g`.
fn encode_row_group(
    factory: &parquet::arrow::arrow_writer::ArrowRowGroupWriterFactory,
    schema: &Schema,
    g: usize,
    arrays: &[ArrayRef],
) -> parquet::errors::Result<Chunks> {
    let writers = factory.create_column_writers(g)?;
    let mut chunks = Vec::with_capacity(writers.len());
    for (mut w, (field, arr)) in writers.into_iter().zip(schema.fields().iter().zip(arrays)) {
        for leaf in compute_leaves(field, arr)? {
            w.write(&leaf)?;
        }
        chunks.push(w.close()?);
    }
    Ok(chunks)
}

/// The value buffer of an encoded float column without nulls, for reuse (the writer has let go
/// of it); `None` for any other array.
fn reclaim(a: ArrayRef) -> Option<Vec<f64>> {
    let f = a.as_any().downcast_ref::<Float64Array>().filter(|f| f.nulls().is_none()).cloned();
    drop(a);
    f.and_then(|f| f.into_parts().1.into_inner().into_vec::<f64>().ok())
}

/// What the streaming encoders share: the writer's row-group factory and schema (set when the
/// first rows arrive) and the queue of row groups.
pub(crate) struct EncoderShared {
    factory: std::sync::OnceLock<parquet::arrow::arrow_writer::ArrowRowGroupWriterFactory>,
    schema: std::sync::OnceLock<Arc<Schema>>,
    jobs: std::sync::Mutex<std::sync::mpsc::Receiver<(usize, Vec<Vec<f64>>)>>,
}

/// One streaming encoder thread: row groups from the queue until it closes.
pub(crate) fn encoder_loop(shared: &EncoderShared, done: &std::sync::mpsc::Sender<Encoded>) {
    loop {
        let job = match shared.jobs.lock() {
            Ok(rx) => rx.recv(),
            Err(_) => return,
        };
        let Ok((g, cols)) = job else { return };
        let (Some(factory), Some(schema)) = (shared.factory.get(), shared.schema.get()) else { return };
        let (r, back) = encode_owned(factory, schema, g, cols);
        if done.send((g, r, back)).is_err() {
            return;
        }
    }
}

/// A Parquet file written while its test is still being parsed: full row groups go to the
/// encoder threads as soon as their rows are in; [`StreamSink::finish`] sends the last one,
/// appends them in order and writes the footer with the provenance. The same bytes as
/// [`write_test`] on the assembled test.
pub(crate) struct StreamSink<'a> {
    dest: &'a Path,
    out: Option<&'a mut std::io::BufWriter<std::fs::File>>,
    fw: Option<parquet::file::writer::SerializedFileWriter<&'a mut std::io::BufWriter<std::fs::File>>>,
    shared: &'a EncoderShared,
    jobs: Option<std::sync::mpsc::SyncSender<(usize, Vec<Vec<f64>>)>>,
    done: std::sync::mpsc::Receiver<Encoded>,
    encoded: std::collections::BTreeMap<usize, parquet::errors::Result<Chunks>>,
    spare: Vec<Vec<Vec<f64>>>,
    pending: Vec<Vec<f64>>,
    groups: usize,
    conditions: Conditions,
    zstd_level: i32,
    row_group_rows: usize,
}

/// The queue ends of a streaming write: the encoders' shared state and the sink's channels.
pub(crate) type StreamQueues = (EncoderShared, std::sync::mpsc::SyncSender<(usize, Vec<Vec<f64>>)>);

/// The encoders' shared state and the sending end of their queue (two row groups waiting at
/// most).
pub(crate) fn stream_queues() -> StreamQueues {
    let (tx, rx) = std::sync::mpsc::sync_channel(2);
    (
        EncoderShared {
            factory: std::sync::OnceLock::new(),
            schema: std::sync::OnceLock::new(),
            jobs: std::sync::Mutex::new(rx),
        },
        tx,
    )
}

impl<'a> StreamSink<'a> {
    /// A sink writing to `out` (an [`mrlab_core::AtomicFile`]'s writer for `dest`).
    #[allow(clippy::too_many_arguments)] // the output, the queues and the writer settings
    pub(crate) fn new(
        dest: &'a Path,
        out: &'a mut std::io::BufWriter<std::fs::File>,
        shared: &'a EncoderShared,
        jobs: std::sync::mpsc::SyncSender<(usize, Vec<Vec<f64>>)>,
        done: std::sync::mpsc::Receiver<Encoded>,
        conditions: Conditions,
        zstd_level: i32,
        row_group_rows: usize,
    ) -> Self {
        Self {
            dest,
            out: Some(out),
            fw: None,
            shared,
            jobs: Some(jobs),
            done,
            encoded: std::collections::BTreeMap::new(),
            spare: Vec::new(),
            pending: Vec::new(),
            groups: 0,
            conditions,
            zstd_level,
            row_group_rows: row_group_rows.max(1),
        }
    }

    /// Takes finished row groups (and their buffers back); with `block`, until all are in.
    fn collect(&mut self, block: bool) {
        while !(block && self.encoded.len() >= self.groups) {
            let msg = if block { self.done.recv().ok() } else { self.done.try_recv().ok() };
            let Some((g, r, back)) = msg else { return };
            self.encoded.insert(g, r);
            if back.len() == self.pending.len() {
                self.spare.push(back);
            }
        }
    }

    fn send_group(&mut self, rows: usize) -> Result<()> {
        self.collect(false);
        let mut group = self.spare.pop().unwrap_or_else(|| self.pending.iter().map(|_| Vec::new()).collect());
        for (dst, src) in group.iter_mut().zip(&mut self.pending) {
            dst.clear();
            dst.extend_from_slice(&src[..rows]);
            src.drain(..rows);
        }
        let jobs = self.jobs.as_ref().ok_or_else(|| perr(self.dest, "stream already finished"))?;
        jobs.send((self.groups, group)).map_err(|_| perr(self.dest, "the encoder threads stopped"))?;
        self.groups += 1;
        Ok(())
    }

    /// Sends the last rows, waits for every row group, appends them in order and writes the
    /// footer with `prov`.
    ///
    /// # Errors
    /// An encoding or I/O failure.
    pub(crate) fn finish(mut self, prov: &Provenance) -> Result<()> {
        let rest = self.pending.first().map_or(0, Vec::len);
        if rest > 0 || self.groups == 0 {
            self.send_group(rest)?;
        }
        drop(self.jobs.take());
        self.collect(true);
        let mut fw = self.fw.take().ok_or_else(|| perr(self.dest, "no rows were written"))?;
        for g in 0..self.groups {
            let chunks = self
                .encoded
                .remove(&g)
                .ok_or_else(|| perr(self.dest, "an encoder thread stopped"))?
                .map_err(|e| perr(self.dest, e))?;
            let mut rg = fw.next_row_group().map_err(|e| perr(self.dest, e))?;
            for c in chunks {
                c.append_to_row_group(&mut rg).map_err(|e| perr(self.dest, e))?;
            }
            rg.close().map_err(|e| perr(self.dest, e))?;
        }
        let prov_json = serde_json::to_string(prov).map_err(|e| perr(self.dest, e))?;
        fw.append_key_value_metadata(KeyValue::new("mrlab.provenance".to_owned(), prov_json));
        fw.close().map_err(|e| perr(self.dest, e))?;
        Ok(())
    }
}

impl crate::formats::daq::RowSink for StreamSink<'_> {
    fn start(&mut self, id: &str, columns: &[Column]) -> Result<()> {
        let nullable = vec![false; columns.len()];
        let (schema, props) = schema_and_props(
            self.dest,
            columns,
            &nullable,
            &[],
            &self.conditions,
            id,
            self.zstd_level,
            self.row_group_rows,
        )?;
        let out = self.out.take().ok_or_else(|| perr(self.dest, "stream started twice"))?;
        let w = ArrowWriter::try_new(out, schema.clone(), Some(props)).map_err(|e| perr(self.dest, e))?;
        let (fw, factory) = w.into_serialized_writer().map_err(|e| perr(self.dest, e))?;
        self.fw = Some(fw);
        let _ = self.shared.factory.set(factory);
        let _ = self.shared.schema.set(schema);
        self.pending = columns.iter().map(|_| Vec::new()).collect();
        Ok(())
    }

    fn rows(&mut self, columns: Vec<Vec<f64>>) -> Result<()> {
        for (p, c) in self.pending.iter_mut().zip(columns) {
            p.extend_from_slice(&c);
        }
        while self.pending.first().map_or(0, Vec::len) >= self.row_group_rows {
            self.send_group(self.row_group_rows)?;
        }
        Ok(())
    }
}

/// Writes one test to `dest` atomically.
///
/// # Errors
/// Arrow/Parquet encoding or I/O failures; `dest` is then left untouched.
pub fn write_test(dest: &Path, test: &Test, prov: &Provenance, zstd_level: i32, row_group_rows: usize) -> Result<()> {
    let nullable: Vec<bool> = test.columns.iter().map(|c| c.values.iter().any(|v| v.is_nan())).collect();
    let text: Vec<&str> = test.text_columns.iter().map(|(n, _)| n.as_str()).collect();
    let (schema, props) = schema_and_props(
        dest,
        &test.columns,
        &nullable,
        &text,
        &prov.conditions,
        &test.id,
        zstd_level,
        row_group_rows,
    )?;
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
        let encoded: std::sync::Mutex<Vec<Option<parquet::errors::Result<Chunks>>>> =
            std::sync::Mutex::new((0..groups).map(|_| None).collect());
        let encode =
            |g: usize, spare: &mut Vec<Vec<f64>>| -> parquet::errors::Result<Chunks> {
                let start = g * step;
                let len = step.min(n - start);
                let arrays: Vec<ArrayRef> =
                    test.columns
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
                        .chain(test.text_columns.iter().map(|(_, vals)| {
                            Arc::new(StringArray::from(vals[start..start + len].to_vec())) as ArrayRef
                        }))
                        .collect();
                let chunks = encode_row_group(&factory, &schema, g, &arrays)?;
                // take the value buffers back
                for (a, buf) in arrays.into_iter().zip(spare.iter_mut()) {
                    if let Some(v) = reclaim(a) {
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
    let prov_text = kv
        .iter()
        .find(|k| k.key == "mrlab.provenance")
        .and_then(|k| k.value.clone())
        .ok_or_else(|| perr(path, "no mrlab.provenance metadata (not written by mrlab ingest)"))?;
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
