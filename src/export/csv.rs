//! CSV (RFC 4180): a header of the column names, then one line per row.

use super::{ExportError, Sink, io};
use crate::store::{Column, Value};
use std::borrow::Cow;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// A field as CSV writes it: quoted, with its quotes doubled, when it holds a comma, a quote or
/// a line break.
pub fn field(s: &str) -> Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        Cow::Owned(format!("\"{}\"", s.replace('"', "\"\"")))
    } else {
        Cow::Borrowed(s)
    }
}

pub(super) struct CsvSink {
    out: BufWriter<std::fs::File>,
    path: PathBuf,
    width: usize,
}

impl CsvSink {
    pub(super) fn new(
        file: std::fs::File,
        path: &Path,
        columns: &[Column],
    ) -> Result<CsvSink, ExportError> {
        let mut out = BufWriter::with_capacity(1 << 20, file);
        let header: Vec<&str> = columns.iter().map(|c| c.name).collect();
        writeln!(out, "{}", header.join(",")).map_err(io(path))?;
        Ok(CsvSink {
            out,
            path: path.to_path_buf(),
            width: columns.len(),
        })
    }

    fn write_row(&mut self, values: &[Value<'_>]) -> std::io::Result<()> {
        for (k, v) in values.iter().enumerate() {
            if k > 0 {
                self.out.write_all(b",")?;
            }
            match *v {
                Value::Null => {}
                Value::Integer(i) => write!(self.out, "{i}")?,
                // Debug is the shortest text that reads back to the same bits.
                Value::Real(x) => write!(self.out, "{x:?}")?,
                Value::Text(s) => self.out.write_all(field(s).as_bytes())?,
            }
        }
        self.out.write_all(b"\n")
    }
}

impl Sink for CsvSink {
    fn row(&mut self, values: &[Value<'_>]) -> Result<(), ExportError> {
        let r = self.write_row(values);
        r.map_err(io(&self.path))
    }

    fn width(&self) -> usize {
        self.width
    }

    fn finish(self: Box<Self>) -> Result<(), ExportError> {
        let path = self.path;
        let file = self.out.into_inner().map_err(|e| ExportError::Io {
            path: path.clone(),
            source: e.into_error(),
        })?;
        file.sync_all().map_err(io(&path))
    }
}
