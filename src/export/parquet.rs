//! Apache Parquet through the `parquet` crate's arrow writer: each column is buffered for a row
//! group of [`ROW_GROUP`] rows, then handed over as an arrow array (texts as dictionary arrays
//! of their runs, so no text is copied a row); a missing value is a null, which Parquet
//! writes as an OPTIONAL column's definition level of 0. The file carries no arrow schema: readers see plain Parquet columns
//! (texts as UTF-8 strings, dictionary-encoded as Parquet does anyway).

use super::{ExportError, Sink};
use crate::store::{Column, Kind, Value};
use arrow_array::StringArray;
use arrow_array::types::Int32Type;
use arrow_array::{ArrayRef, DictionaryArray, Float64Array, Int32Array, Int64Array, RecordBatch};
use arrow_buffer::{NullBuffer, ScalarBuffer};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_writer::ArrowWriterOptions;
use parquet::basic::Compression;
use parquet::errors::ParquetError;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

/// Rows per row group: at most 45 columns of 8 bytes, about 47 MB a group, of which two are
/// held at once (one filling, one encoding).
pub(super) const ROW_GROUP: usize = 1 << 17;

/// A column's present values, in row order (which rows have none is in `Buffer::present`).
enum Values {
    /// Texts as runs of one value, so that a job's id over its rows is one entry here.
    Text(Vec<(String, usize)>),
    Integer(Vec<i64>),
    Real(Vec<f64>),
}

struct Buffer {
    column: Column,
    values: Values,
    /// Whether each row has a value, for a nullable column only (the array's null mask).
    present: Vec<bool>,
}

type FileWriter = ArrowWriter<BufWriter<std::fs::File>>;

/// Writes a table's rows as Parquet. Rows are buffered here, a row group at a time; each full
/// group is handed to an encoder thread, which owns the file, while the next group fills, so
/// that reading the store and encoding share the cores. The groups reach the file in order,
/// the same bytes as one thread would write.
pub(super) struct ParquetSink {
    buffers: Vec<Buffer>,
    rows: usize,
    /// Rows per row group.
    group: usize,
    path: PathBuf,
    /// Full groups to the encoder; a rendezvous, so at most two groups are held at once (one
    /// filling here, one encoding).
    to_encoder: Option<SyncSender<Vec<Buffer>>>,
    encoder: Option<JoinHandle<Result<FileWriter, ParquetError>>>,
}

fn schema(columns: &[Column]) -> SchemaRef {
    let fields: Vec<Field> = columns
        .iter()
        .map(|c| {
            let kind = match c.kind {
                Kind::Text => {
                    DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8))
                }
                Kind::Integer => DataType::Int64,
                Kind::Real => DataType::Float64,
            };
            Field::new(c.name, kind, c.nullable)
        })
        .collect();
    Arc::new(Schema::new(fields))
}

impl ParquetSink {
    pub(super) fn new(
        file: std::fs::File,
        path: &Path,
        columns: &[Column],
        campaign: &str,
        group: usize,
    ) -> Result<ParquetSink, ExportError> {
        let fail = |source| ExportError::Parquet {
            path: path.to_path_buf(),
            source,
        };
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_created_by(format!("sweep {}", env!("CARGO_PKG_VERSION")))
            .set_key_value_metadata(Some(vec![KeyValue::new(
                "sweep.campaign".to_string(),
                campaign.to_string(),
            )]))
            .set_max_row_group_row_count(Some(group))
            .build();
        let schema = schema(columns);
        let writer = ArrowWriter::try_new_with_options(
            BufWriter::with_capacity(1 << 20, file),
            schema.clone(),
            ArrowWriterOptions::new()
                .with_properties(props)
                .with_skip_arrow_metadata(true),
        )
        .map_err(fail)?;
        let (to_encoder, groups) = sync_channel::<Vec<Buffer>>(0);
        let encoder = std::thread::Builder::new()
            .name("parquet-encoder".into())
            .spawn(move || encode(writer, schema, groups))
            .map_err(|e| ExportError::Io {
                path: path.to_path_buf(),
                source: e,
            })?;
        Ok(ParquetSink {
            buffers: empty_buffers(columns),
            rows: 0,
            group,
            path: path.to_path_buf(),
            to_encoder: Some(to_encoder),
            encoder: Some(encoder),
        })
    }

    /// Hands the buffered rows to the encoder as one row group (the arrays take the buffers'
    /// memory), and starts empty buffers.
    fn flush(&mut self) -> Result<(), ExportError> {
        if self.rows == 0 {
            return Ok(());
        }
        let columns: Vec<Column> = self.buffers.iter().map(|b| b.column).collect();
        let full = std::mem::replace(&mut self.buffers, empty_buffers(&columns));
        self.rows = 0;
        let sent = self.to_encoder.as_ref().map(|tx| tx.send(full));
        if !matches!(sent, Some(Ok(()))) {
            // The encoder stopped: its error says why.
            return Err(self.join().err().unwrap_or_else(|| ExportError::Parquet {
                path: self.path.clone(),
                source: ParquetError::General("the encoder stopped".into()),
            }));
        }
        Ok(())
    }

    /// Stops the encoder and takes the file's writer back from it.
    fn join(&mut self) -> Result<FileWriter, ExportError> {
        self.to_encoder = None;
        let fail = |source| ExportError::Parquet {
            path: self.path.clone(),
            source,
        };
        match self.encoder.take() {
            None => Err(fail(ParquetError::General("the encoder stopped".into()))),
            Some(h) => match h.join() {
                Ok(r) => r.map_err(fail),
                Err(panic) => std::panic::resume_unwind(panic),
            },
        }
    }
}

impl Drop for ParquetSink {
    /// A sink dropped unfinished (its export failed) still waits for its encoder, so that no
    /// thread writes the file after the export has returned.
    fn drop(&mut self) {
        self.to_encoder = None;
        if let Some(h) = self.encoder.take() {
            let _ = h.join();
        }
    }
}

fn empty_buffers(columns: &[Column]) -> Vec<Buffer> {
    columns
        .iter()
        .map(|&column| Buffer {
            column,
            values: match column.kind {
                Kind::Text => Values::Text(vec![]),
                Kind::Integer => Values::Integer(vec![]),
                Kind::Real => Values::Real(vec![]),
            },
            present: vec![],
        })
        .collect()
}

/// The encoder thread: writes each group it is given as a row group, in order; returns the
/// writer when the groups end, or the first error.
fn encode(
    mut writer: FileWriter,
    schema: SchemaRef,
    groups: Receiver<Vec<Buffer>>,
) -> Result<FileWriter, ParquetError> {
    for buffers in groups {
        let columns: Vec<ArrayRef> = buffers.into_iter().map(array).collect();
        let batch = RecordBatch::try_new(schema.clone(), columns)?;
        writer.write(&batch)?;
        // One row group a group, the last one too.
        writer.flush()?;
    }
    Ok(writer)
}

/// A buffered column as an arrow array, one slot a row (a missing value a null).
fn array(b: Buffer) -> ArrayRef {
    // Which rows hold a value: every row of a REQUIRED column.
    let present = b.column.nullable.then_some(b.present);
    let nulls = present.as_deref().map(NullBuffer::from);
    match b.values {
        Values::Text(runs) => {
            // One key a row, the index of its run (0 where a row has no value).
            let mut keys: Vec<i32> = vec![];
            for (k, &(_, n)) in runs.iter().enumerate() {
                keys.extend(std::iter::repeat_n(k as i32, n));
            }
            let values = StringArray::from_iter_values(runs.iter().map(|r| r.0.as_str()));
            let keys = Int32Array::new(spread(present.as_deref(), keys), nulls);
            Arc::new(DictionaryArray::<Int32Type>::new(keys, Arc::new(values)))
        }
        Values::Integer(v) => Arc::new(Int64Array::new(spread(present.as_deref(), v), nulls)),
        Values::Real(v) => Arc::new(Float64Array::new(spread(present.as_deref(), v), nulls)),
    }
}

/// The present values `v` spread over the rows that `present` marks (0 where a row has none),
/// or `v` itself, without a copy, for a REQUIRED column.
fn spread<T: Copy + Default + arrow_buffer::ArrowNativeType>(
    present: Option<&[bool]>,
    v: Vec<T>,
) -> ScalarBuffer<T> {
    let Some(p) = present else {
        return ScalarBuffer::from(v);
    };
    let mut next = v.into_iter();
    let out: Vec<T> = p
        .iter()
        .map(|&here| {
            if here {
                next.next().unwrap_or_default()
            } else {
                T::default()
            }
        })
        .collect();
    ScalarBuffer::from(out)
}

impl Buffer {
    /// Appends `value` to `times` rows of the column.
    #[inline]
    fn push(&mut self, value: Value<'_>, times: usize, path: &Path) -> Result<(), ExportError> {
        let present = !matches!(value, Value::Null);
        match (&mut self.values, value) {
            (_, Value::Null) if self.column.nullable => {}
            (Values::Text(runs), Value::Text(s)) => match runs.last_mut() {
                Some((last, n)) if last == s => *n += times,
                _ => runs.push((s.to_string(), times)),
            },
            (Values::Integer(v), Value::Integer(i)) if times == 1 => v.push(i),
            (Values::Real(v), Value::Real(x)) if times == 1 => v.push(x),
            (Values::Integer(v), Value::Integer(i)) => v.extend(std::iter::repeat_n(i, times)),
            (Values::Real(v), Value::Real(x)) => v.extend(std::iter::repeat_n(x, times)),
            (_, other) => {
                return Err(ExportError::Parquet {
                    path: path.to_path_buf(),
                    source: ParquetError::General(format!(
                        "column {} ({:?}{}) cannot hold {other:?}",
                        self.column.name,
                        self.column.kind,
                        if self.column.nullable {
                            ", nullable"
                        } else {
                            ""
                        }
                    )),
                });
            }
        }
        if self.column.nullable {
            if times == 1 {
                self.present.push(present);
            } else {
                self.present.extend(std::iter::repeat_n(present, times));
            }
        }
        Ok(())
    }
}

impl Sink for ParquetSink {
    fn row(&mut self, values: &[Value<'_>]) -> Result<(), ExportError> {
        self.rows_sharing(values, &[])
    }

    /// The head's values are appended once for all the rows of a row group that share them
    /// (a text extends its run), the tails' row by row; the row groups end where one row at a
    /// time would end them.
    fn rows_sharing(&mut self, head: &[Value<'_>], tails: &[Value<'_>]) -> Result<(), ExportError> {
        let width = self.buffers.len() - head.len();
        debug_assert!(width == 0 && tails.is_empty() || width > 0 && tails.len() % width == 0);
        let mut left = if width == 0 { 1 } else { tails.len() / width };
        let mut tails = tails;
        while left > 0 {
            let take = left.min(self.group - self.rows);
            let (heads, rest) = self.buffers.split_at_mut(head.len());
            for (b, &value) in heads.iter_mut().zip(head) {
                b.push(value, take, &self.path)?;
            }
            if width > 0 {
                for tail in tails[..take * width].chunks_exact(width) {
                    for (b, &value) in rest.iter_mut().zip(tail) {
                        b.push(value, 1, &self.path)?;
                    }
                }
                tails = &tails[take * width..];
            }
            left -= take;
            self.rows += take;
            if self.rows == self.group {
                self.flush()?;
            }
        }
        Ok(())
    }

    fn width(&self) -> usize {
        self.buffers.len()
    }

    fn finish(mut self: Box<Self>) -> Result<(), ExportError> {
        let path = self.path.clone();
        let fail = |source| ExportError::Parquet {
            path: path.clone(),
            source,
        };
        self.flush()?;
        let out = self.join()?.into_inner().map_err(fail)?;
        let file = out.into_inner().map_err(|e| ExportError::Io {
            path: path.clone(),
            source: e.into_error(),
        })?;
        file.sync_all().map_err(super::io(&path))
    }
}
