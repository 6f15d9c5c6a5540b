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

/// Rows per row group: at most 45 columns of 8 bytes, about 47 MB buffered.
pub(super) const ROW_GROUP: usize = 1 << 17;

enum Values {
    Text(Vec<ByteArray>),
    Integer(Vec<i64>),
    Real(Vec<f64>),
}

struct Buffer {
    column: Column,
    values: Values,
    /// Definition levels, for an OPTIONAL column only.
    defs: Vec<i16>,
}

pub(super) struct ParquetSink {
    writer: SerializedFileWriter<BufWriter<std::fs::File>>,
    buffers: Vec<Buffer>,
    rows: usize,
    /// Rows per row group.
    group: usize,
    path: PathBuf,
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
        let buffers = columns
            .iter()
            .map(|&column| Buffer {
                column,
                values: match column.kind {
                    Kind::Text => Values::Text(vec![]),
                    Kind::Integer => Values::Integer(vec![]),
                    Kind::Real => Values::Real(vec![]),
                },
                defs: vec![],
            })
            .collect();
        Ok(ParquetSink {
            writer,
            buffers,
            rows: 0,
            group,
            path: path.to_path_buf(),
        })
    }

    fn flush(&mut self) -> Result<(), ParquetError> {
        if self.rows == 0 {
            return Ok(());
        }
        let mut group = self.writer.next_row_group()?;
        for b in &mut self.buffers {
            let mut col = group
                .next_column()?
                .ok_or_else(|| ParquetError::General("fewer columns than the schema".into()))?;
            let defs = b.column.nullable.then_some(&b.defs[..]);
            match &mut b.values {
                Values::Text(v) => {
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
        self.rows = 0;
        Ok(())
    }
}

impl Sink for ParquetSink {
    fn row(&mut self, values: &[Value<'_>]) -> Result<(), ExportError> {
        debug_assert_eq!(values.len(), self.buffers.len());
        for (b, &value) in self.buffers.iter_mut().zip(values) {
            let present = !matches!(value, Value::Null);
            match (&mut b.values, value) {
                (_, Value::Null) if b.column.nullable => {}
                (Values::Text(v), Value::Text(s)) => {
                    // A text repeated from the row before (a job's id over its rows) shares
                    // that row's bytes.
                    let same = v.last().filter(|last| last.data() == s.as_bytes()).cloned();
                    v.push(same.unwrap_or_else(|| ByteArray::from(s.as_bytes().to_vec())));
                }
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
            let r = self.flush();
            r.map_err(|source| ExportError::Parquet {
                path: self.path.clone(),
                source,
            })?;
        }
        Ok(())
    }

    fn finish(mut self: Box<Self>) -> Result<(), ExportError> {
        let path = self.path.clone();
        let fail = |source| ExportError::Parquet {
            path: path.clone(),
            source,
        };
        self.flush().map_err(fail)?;
        let out = self.writer.into_inner().map_err(fail)?;
        let file = out.into_inner().map_err(|e| ExportError::Io {
            path: path.clone(),
            source: e.into_error(),
        })?;
        file.sync_all().map_err(super::io(&path))
    }
}
