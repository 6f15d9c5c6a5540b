//! The distributions in long form: a stored distribution (JSON, one per job, sample and kind)
//! becomes one row per entry. An entry that is a list of numbers gives `x`, `y`, `z`, `w` in
//! its order (`mass` [m, N_m], `partial_clusters` [layer, m, r_g, starts], ...); an entry that
//! is a number, as in `coordination` [N_0, N_1, ...], gives its position as `x` and itself as
//! `y`.

use super::ExportError;
use crate::store::Cell;

/// Spreads stored distributions into rows, counting them.
#[derive(Default)]
pub(super) struct Spread {
    pub count: u64,
    row: Vec<Cell>,
}

fn real(x: Option<f64>) -> Cell {
    x.map_or(Cell::Null, Cell::Real)
}

impl Spread {
    /// `stored`: job_id, idx, t, kind, data (the store's distribution row); `each` gets the rows
    /// job_id, idx, t, kind, x, y, z, w.
    pub(super) fn rows(
        &mut self,
        stored: &mut [Cell],
        mut each: impl FnMut(&mut [Cell]) -> Result<(), ExportError>,
    ) -> Result<(), ExportError> {
        let [job, idx, t, kind, Cell::Text(data)] = &*stored else {
            unreachable!("a stored distribution is job_id, idx, t, kind, data");
        };
        let bad = |detail: String| ExportError::Distribution {
            job_id: text(job),
            idx: match idx {
                Cell::Integer(i) => *i,
                _ => -1,
            },
            kind: text(kind),
            detail,
        };
        // A list of lists of numbers (the usual shape), else a list of numbers: typed parses,
        // which are several times faster than one that first buffers each entry to see its
        // shape.
        let entries: Vec<[Option<f64>; 4]> =
            match serde_json::from_str::<Vec<Vec<Option<f64>>>>(data) {
                Ok(rows) => rows
                    .into_iter()
                    .enumerate()
                    .map(|(k, v)| {
                        if v.is_empty() || v.len() > 4 || v[0].is_none() {
                            return Err(bad(format!(
                                "entry {k} has {} values (1 to 4 expected, the first a number)",
                                v.len()
                            )));
                        }
                        let mut out = [None; 4];
                        out[..v.len()].copy_from_slice(&v);
                        Ok(out)
                    })
                    .collect::<Result<_, _>>()?,
                Err(e) => match serde_json::from_str::<Vec<f64>>(data) {
                    Ok(values) => values
                        .into_iter()
                        .enumerate()
                        .map(|(k, v)| [Some(k as f64), Some(v), None, None])
                        .collect(),
                    Err(_) => return Err(bad(format!("not a list of entries: {e}"))),
                },
            };
        for xyzw in entries {
            self.row.clear();
            self.row
                .extend([job.clone(), idx.clone(), t.clone(), kind.clone()]);
            self.row.extend(xyzw.map(real));
            each(&mut self.row)?;
            self.count += 1;
        }
        Ok(())
    }
}

fn text(c: &Cell) -> String {
    match c {
        Cell::Text(s) => s.clone(),
        other => format!("{other:?}"),
    }
}
