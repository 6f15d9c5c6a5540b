//! Apache Parquet through the `parquet` crate's column writers (no arrow): each column is
//! buffered for a row group of [`ROW_GROUP`] rows, then written; a missing value is a
//! definition level of 0 in an OPTIONAL column.

use super::{ExportError, Sink};
use crate::store::{Column, Kind, Value};
use parquet::basic::{Compression, LogicalType, Repetition, Type as Physical};
use parquet::data_type::{ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::errors::ParquetError;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

/// Rows per row group: at most 45 columns of 8 bytes, about 47 MB a group, of which two are
/// held at once (one filling, one encoding).
pub(super) const ROW_GROUP: usize = 1 << 17;

enum Values {
    /// Texts as runs of one value, so that a job's id over its rows is one entry here; the
    /// encoder spreads them into one value a row.
    Text(Vec<(ByteArray, usize)>, Vec<ByteArray>),
    Integer(Vec<i64>),
    Real(Vec<f64>),
}

struct Buffer {
    column: Column,
    values: Values,
    /// Definition levels, for an OPTIONAL column only.
    defs: Vec<i16>,
}

type FileWriter = SerializedFileWriter<BufWriter<std::fs::File>>;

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
    /// Full groups to the encoder; a rendezvous, so at most two groups are held at once.
    to_encoder: Option<SyncSender<Vec<Buffer>>>,
    /// Emptied groups back from the encoder, to be filled again.
    spare: Receiver<Vec<Buffer>>,
    /// Whether the second set of buffers has been made.
    second: bool,
    encoder: Option<JoinHandle<Result<FileWriter, ParquetError>>>,
}

fn schema(columns: &[Column]) -> Result<Type, ParquetError> {
    let mut fields = vec![];
    for c in columns {
        let (physical, logical) = match c.kind {
            Kind::Text => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
            Kind::Integer => (Physical::INT64, None),
            Kind::Real => (Physical::DOUBLE, None),
        };
        let repetition = if c.nullable {
            Repetition::OPTIONAL
        } else {
            Repetition::REQUIRED
        };
        fields.push(Arc::new(
            Type::primitive_type_builder(c.name, physical)
                .with_repetition(repetition)
                .with_logical_type(logical)
                .build()?,
        ));
    }
    Type::group_type_builder("schema")
        .with_fields(fields)
        .build()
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
            .build();
        let writer = SerializedFileWriter::new(
            BufWriter::with_capacity(1 << 20, file),
            Arc::new(schema(columns).map_err(fail)?),
            Arc::new(props),
        )
        .map_err(fail)?;
        let (to_encoder, groups) = sync_channel::<Vec<Buffer>>(0);
        let (give_back, spare) = sync_channel(1);
        let encoder = std::thread::Builder::new()
            .name("parquet-encoder".into())
            .spawn(move || encode(writer, groups, give_back))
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
            spare,
            second: false,
            encoder: Some(encoder),
        })
    }

    /// Hands the buffered rows to the encoder as one row group, and takes empty buffers back.
    fn flush(&mut self) -> Result<(), ExportError> {
        if self.rows == 0 {
            return Ok(());
        }
        // Two sets of buffers take turns: the first flush makes the second, and each later one
        // waits for the encoder to empty the set it holds (a set's memory is reused, not
        // allocated again). Should the encoder have stopped, the send below says why.
        let next = if self.second {
            self.spare.recv().ok()
        } else {
            self.second = true;
            None
        };
        let next = next.unwrap_or_else(|| {
            let columns: Vec<Column> = self.buffers.iter().map(|b| b.column).collect();
            empty_buffers(&columns)
        });
        let full = std::mem::replace(&mut self.buffers, next);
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
                Kind::Text => Values::Text(vec![], vec![]),
                Kind::Integer => Values::Integer(vec![]),
                Kind::Real => Values::Real(vec![]),
            },
            defs: vec![],
        })
        .collect()
}

/// The encoder thread: writes each group it is given as a row group, in order, and gives its
/// emptied buffers back; returns the writer when the groups end, or the first error.
fn encode(
    mut writer: FileWriter,
    groups: Receiver<Vec<Buffer>>,
    give_back: SyncSender<Vec<Buffer>>,
) -> Result<FileWriter, ParquetError> {
    for mut buffers in groups {
        write_group(&mut writer, &mut buffers)?;
        // Once the sink has finished, nobody takes the set back: it is dropped.
        let _ = give_back.send(buffers);
    }
    Ok(writer)
}

fn write_group(writer: &mut FileWriter, buffers: &mut [Buffer]) -> Result<(), ParquetError> {
    let mut group = writer.next_row_group()?;
    for b in buffers.iter_mut() {
        let mut col = group
            .next_column()?
            .ok_or_else(|| ParquetError::General("fewer columns than the schema".into()))?;
        let defs = b.column.nullable.then_some(&b.defs[..]);
        match &mut b.values {
            Values::Text(runs, v) => {
                for (value, n) in runs.drain(..) {
                    v.extend(std::iter::repeat_n(value, n));
                }
                col.typed::<ByteArrayType>().write_batch(v, defs, None)?;
                v.clear();
            }
            Values::Integer(v) => {
                col.typed::<Int64Type>().write_batch(v, defs, None)?;
                v.clear();
            }
            Values::Real(v) => {
                col.typed::<DoubleType>().write_batch(v, defs, None)?;
                v.clear();
            }
        }
        col.close()?;
        b.defs.clear();
    }
    group.close()?;
    Ok(())
}

impl Sink for ParquetSink {
    fn row(&mut self, values: &[Value<'_>]) -> Result<(), ExportError> {
        debug_assert_eq!(values.len(), self.buffers.len());
        for (b, &value) in self.buffers.iter_mut().zip(values) {
            let present = !matches!(value, Value::Null);
            match (&mut b.values, value) {
                (_, Value::Null) if b.column.nullable => {}
                (Values::Text(runs, _), Value::Text(s)) => match runs.last_mut() {
                    Some((last, n)) if last.data() == s.as_bytes() => *n += 1,
                    _ => runs.push((ByteArray::from(s.as_bytes().to_vec()), 1)),
                },
                (Values::Integer(v), Value::Integer(i)) => v.push(i),
                (Values::Real(v), Value::Real(x)) => v.push(x),
                (_, other) => {
                    return Err(ExportError::Parquet {
                        path: self.path.clone(),
                        source: ParquetError::General(format!(
                            "column {} ({:?}{}) cannot hold {other:?}",
                            b.column.name,
                            b.column.kind,
                            if b.column.nullable { ", nullable" } else { "" }
                        )),
                    });
                }
            }
            if b.column.nullable {
                b.defs.push(i16::from(present));
            }
        }
        self.rows += 1;
        if self.rows == self.group {
            self.flush()?;
        }
        Ok(())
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
