//! What the store's calls can fail with.

use super::Damage;

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("no database at {0} (plan a sweep first: `sweep plan sweeps/quick.toml`)")]
    Missing(String),
    #[error("{path} is not a SQLite database (corrupt or another kind of file): {detail}")]
    NotSqlite { path: String, detail: String },
    #[error("{path} is a SQLite database but not a sweep database (it has tables: {tables})")]
    Foreign { path: String, tables: String },
    #[error(
        "{path} was written by a newer sweep (schema version {found}; this sweep {version} knows up to {known}): \
         upgrade sweep to read it"
    )]
    Newer {
        path: String,
        found: i64,
        known: i64,
        version: &'static str,
    },
    #[error(
        "{path} is at schema version {found} and this sweep reads version {known}: {what} \
         writes nothing, so it does not migrate the file; a command that writes (`sweep run`, \
         `plan` or `refit`) migrates it, on a copy if the original must stay as it is"
    )]
    Older {
        path: String,
        found: i64,
        known: i64,
        what: String,
    },
    #[error("{0}")]
    Damaged(Damage),
    #[error("no campaign named {0:?} in the database")]
    NoCampaign(String),
    #[error(transparent)]
    Sql(#[from] sqlx::Error),
    /// A read through SQLite's C API failed (`code` is SQLite's result code).
    #[error("SQLite error {code} in `{sql}`: {message}")]
    Raw {
        code: i32,
        message: String,
        sql: String,
    },
    #[error(transparent)]
    Migrate(#[from] sqlx::migrate::MigrateError),
    /// The lock file beside the database could not be opened or locked.
    #[error("cannot {doing} {}: {source}", path.display())]
    Lock {
        doing: &'static str,
        path: std::path::PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("the folder {} of the database does not exist", .0.display())]
    NoFolder(std::path::PathBuf),
    #[error(
        "{shard} has schema version {version} and this database {mine}: merge with the sweep that wrote the shard"
    )]
    ShardSchema {
        shard: String,
        version: i64,
        mine: i64,
    },
    #[error("{shard} cannot be read whole ({source}), so nothing of it was merged")]
    ShardUnreadable {
        shard: String,
        #[source]
        source: Box<StoreError>,
    },
    #[error(
        "{shard} failed its check, so nothing of it was merged ({count} problems: {shown}); `sweep --db {shard} doctor` lists them"
    )]
    ShardDamaged {
        shard: String,
        count: usize,
        /// The first three problems, then "..." if there are more.
        shown: String,
    },
    #[error(
        "{shard} holds jobs of campaign {campaign:?} that this database does not have: a shard of another campaign or database"
    )]
    ShardForeign { shard: String, campaign: String },
}

pub type Result<T> = std::result::Result<T, StoreError>;
