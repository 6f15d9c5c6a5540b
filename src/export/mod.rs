//! `sweep export`: a campaign's tidy tables as files, one per table, Parquet or CSV.
//!
//! The store streams each table's rows ([`Store::export_rows`]); a [`Sink`] writes each row as
//! it comes, into a partial file beside its final name. Only when every table is written whole
//! are the partial files renamed into place, so an export that fails, or is killed, leaves no
//! file under a final name that is not complete.

mod csv;
mod dist;
mod parquet;

pub use csv::field as csv_field;

use crate::analysis::schedule::SAME_TIME;
use crate::store::{Column, Store, StoreError, Table, Value};
use std::path::{Path, PathBuf};

/// The files' format.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Format {
    /// Apache Parquet, Snappy-compressed, one row group per 2^17 rows.
    #[default]
    Parquet,
    /// CSV (RFC 4180) with a header line; reals in their shortest round-trip form, a missing
    /// value as an empty field.
    Csv,
}

impl Format {
    pub fn extension(self) -> &'static str {
        match self {
            Format::Parquet => "parquet",
            Format::Csv => "csv",
        }
    }
}

/// What to export.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Options {
    pub format: Format,
    /// The tables, each once, in the order given (default: all of them).
    pub tables: Vec<Table>,
}

impl Default for Options {
    fn default() -> Options {
        Options {
            format: Format::Parquet,
            tables: Table::ALL.to_vec(),
        }
    }
}

/// One file written.
#[derive(Clone, Debug, PartialEq)]
pub struct ExportedFile {
    pub table: Table,
    pub path: PathBuf,
    pub rows: u64,
    pub bytes: u64,
}

#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: writing Parquet: {source}", path.display())]
    Parquet {
        path: PathBuf,
        #[source]
        source: ::parquet::errors::ParquetError,
    },
    #[error("distribution '{kind}' of job {job_id} at sample {idx}: {detail}")]
    Distribution {
        job_id: String,
        idx: i64,
        kind: String,
        detail: String,
    },
    #[error("table {table} named twice")]
    TableTwice { table: &'static str },
}

/// A table's writer: takes rows in the table's columns, then finishes the file.
trait Sink {
    fn row(&mut self, values: &[Value<'_>]) -> Result<(), ExportError>;
    /// Rows that share their first columns: each is `head` followed by the next
    /// `columns - head.len()` values of `tails`. The same as a `row` for each, and a sink may
    /// take the shared values once (a distribution's job, sample and kind over its entries).
    fn rows_sharing(&mut self, head: &[Value<'_>], tails: &[Value<'_>]) -> Result<(), ExportError> {
        let width = self.width() - head.len();
        if width == 0 {
            return self.row(head);
        }
        let mut row = head.to_vec();
        for tail in tails.chunks(width) {
            row.truncate(head.len());
            row.extend_from_slice(tail);
            self.row(&row)?;
        }
        Ok(())
    }
    /// The table's number of columns.
    fn width(&self) -> usize;
    /// Writes what is buffered and the file's footer, and syncs it to disk.
    fn finish(self: Box<Self>) -> Result<(), ExportError>;
}

fn sink(
    format: Format,
    file: std::fs::File,
    path: &Path,
    table: Table,
    campaign: &str,
) -> Result<Box<dyn Sink>, ExportError> {
    let columns: &'static [Column] = table.columns();
    Ok(match format {
        Format::Parquet => Box::new(parquet::ParquetSink::new(
            file,
            path,
            columns,
            campaign,
            parquet::ROW_GROUP,
        )?),
        Format::Csv => Box::new(csv::CsvSink::new(file, path, columns)?),
    })
}

/// A file being written under a hidden partial name, removed unless it is kept.
struct Partial {
    path: PathBuf,
    kept: bool,
}

impl Drop for Partial {
    fn drop(&mut self) {
        if !self.kept {
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ExportError + '_ {
    move |source| ExportError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Exports `campaign`'s tables into the folder `out` (created if missing): `TABLE.parquet` or
/// `TABLE.csv` for each table asked for. A file of that name is replaced only once every table
/// has been written whole.
pub async fn export(
    store: &Store,
    campaign: &str,
    out: &Path,
    options: &Options,
) -> Result<Vec<ExportedFile>, ExportError> {
    store.require_campaign(campaign).await?;
    for (k, t) in options.tables.iter().enumerate() {
        if options.tables[..k].contains(t) {
            return Err(ExportError::TableTwice { table: t.name() });
        }
    }
    std::fs::create_dir_all(out).map_err(io(out))?;
    let ext = options.format.extension();
    let mut written = vec![];
    for &table in &options.tables {
        let path = out.join(format!("{}.{ext}", table.name()));
        let partial = Partial {
            path: out.join(format!(".{}.{ext}.partial", table.name())),
            kept: false,
        };
        let file = std::fs::File::create(&partial.path).map_err(io(&partial.path))?;
        let mut sink = sink(options.format, file, &partial.path, table, campaign)?;
        let rows = if table == Table::Distributions {
            let mut spread = dist::Spread::default();
            store
                .export_rows(table, campaign, SAME_TIME, |stored| {
                    spread.rows(stored, |head, tails| sink.rows_sharing(head, tails))
                })
                .await?;
            spread.count
        } else {
            store
                .export_rows(table, campaign, SAME_TIME, |row| sink.row(row))
                .await?
        };
        sink.finish()?;
        written.push((table, partial, path, rows));
    }
    let mut files = vec![];
    for (table, mut partial, path, rows) in written {
        std::fs::rename(&partial.path, &path).map_err(io(&path))?;
        partial.kept = true;
        let bytes = std::fs::metadata(&path).map_err(io(&path))?.len();
        files.push(ExportedFile {
            table,
            path,
            rows,
            bytes,
        });
    }
    Ok(files)
}

#[cfg(test)]
mod tests;
