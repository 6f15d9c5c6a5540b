//! `sweep report`: the paper's collapse curves from a campaign's stored results, averaged over
//! seeds, as figures (SVG, PNG), the CSV of what each plots, and one self-contained `index.html`
//! with the exponents per parameter point and the provenance.
//!
//! - [`load`] reads a campaign's rows from the store into an [`Input`] (the only SQL-facing part);
//! - [`data`] indexes them (samples by job, fits by name, [`points`] over seeds);
//! - [`figures`] builds every [`Figure`] of the paper, [`trends`] the exponents against each
//!   swept parameter, and [`table`] the exponent table (pure);
//! - [`figure`] draws one figure to SVG and PNG, [`picture`] one frame of the gas, [`html`] the
//!   page;
//! - [`write`] puts it all into a folder (the only part that touches files), and [`build`] does
//!   the whole report from a store.

pub mod curves;
mod data;
pub mod figure;
mod figures;
#[cfg(test)]
mod fixtures;
mod html;
mod load;
pub mod picture;
mod points;
mod table;
mod trends;
mod write;

pub use figure::{Axis, Figure, Heat, Marker, Scale, Series, Style};
pub use load::{DISTRIBUTIONS, FRAMES_PER_POINT, Input, load};
pub use points::{Point, points};
pub use table::{ExponentRow, Stat};
pub use write::{Written, write};

use crate::store::JobState;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Every figure of a report of `input`, in page order (pure: nothing drawn or written).
pub fn figures(input: &Input) -> Vec<Figure> {
    figures::figures_of(&data::Data::new(input))
}

/// What can stop a report from being written.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    #[error(transparent)]
    Store(#[from] crate::store::StoreError),
    #[error("cannot write {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot draw {figure}: {source}")]
    Draw {
        figure: String,
        #[source]
        source: figure::DrawError,
    },
    #[error("the report's drawing task failed: {0}")]
    Task(#[from] tokio::task::JoinError),
    #[error("job {job}: its stored frame cannot be read: {message}")]
    Frame { job: String, message: String },
}

impl ReportError {
    fn io(path: &Path, source: std::io::Error) -> ReportError {
        ReportError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// What [`build`] wrote and how long it took.
#[derive(Debug)]
pub struct Built {
    pub written: Written,
    /// Finished jobs in the report.
    pub done: usize,
    pub read_seconds: f64,
    pub total_seconds: f64,
    /// `out/index.html`.
    pub index: PathBuf,
    /// Frames left out because they failed their checksum.
    pub damaged: Vec<crate::store::Damage>,
}

/// The whole report of `campaign` from an open store into the folder `out`.
pub async fn build(
    store: &crate::store::Store,
    campaign: &str,
    out: &Path,
) -> Result<Built, ReportError> {
    let t = Instant::now();
    let input = load(store, campaign).await?;
    let read_seconds = t.elapsed().as_secs_f64();
    let done = input
        .jobs
        .iter()
        .filter(|j| j.state == JobState::Done)
        .count();
    let damaged = input.damaged.clone();
    let dir = out.to_path_buf();
    let written = tokio::task::spawn_blocking(move || write(&input, &dir)).await??;
    Ok(Built {
        written,
        done,
        read_seconds,
        total_seconds: t.elapsed().as_secs_f64(),
        index: out.join("index.html"),
        damaged,
    })
}
