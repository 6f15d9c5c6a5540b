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
    let failed = |shard: &PathBuf| {
        let shard = shard.clone();
        move |source| ExecError::Merge { shard, source }
    };
    let mut out = Vec::with_capacity(shards.len());
    let Some(first) = shards.first() else {
        return Ok(out);
    };
    // Each shard is checked (it alone is read) while the one before it is merged (this
    // database is written): two cores at work. The shards are merged in order, and the first
    // that fails stops the merge, as one at a time would.
    let mut checked = store.check_shard(first).await.map_err(failed(first))?;
    for (k, s) in shards.iter().enumerate() {
        let next = shards.get(k + 1);
        let (merged, next_checked) = tokio::join!(store.merge_checked(checked), async {
            match next {
                Some(n) => Some(store.check_shard(n).await),
                None => None,
            }
        });
        out.push((s.clone(), merged.map_err(failed(s))?));
        match (next, next_checked) {
            (Some(n), Some(c)) => checked = c.map_err(failed(n))?,
            _ => break,
        }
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
