//! Folding shards (one SQLite file per batch task) back into the main store.

use super::ExecError;
use crate::store::{MergeCounts, Store};
use std::path::PathBuf;

/// Merges each shard in turn (idempotent: merging twice adds nothing) and returns what each
/// added. The first shard that cannot be merged stops the merge, naming it; the shards merged
/// before it stay merged.
pub async fn merge_all(
    store: &Store,
    shards: &[PathBuf],
) -> Result<Vec<(PathBuf, MergeCounts)>, ExecError> {
    let mut out = Vec::with_capacity(shards.len());
    for s in shards {
        let c = store.merge(s).await.map_err(|source| ExecError::Merge {
            shard: s.clone(),
            source,
        })?;
        out.push((s.clone(), c));
    }
    Ok(out)
}

/// The shard files of a campaign's submissions (or of every campaign's) that exist.
pub async fn recorded_shards(
    store: &Store,
    campaign: Option<&str>,
) -> Result<Vec<PathBuf>, ExecError> {
    let mut out = vec![];
    for c in super::campaigns_in_scope(store, campaign).await? {
        for s in store.shards(&c).await? {
            let p = PathBuf::from(s);
            if p.exists() {
                out.push(p);
            }
        }
    }
    Ok(out)
}
