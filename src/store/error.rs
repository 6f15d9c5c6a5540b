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
    #[error(transparent)]
    Migrate(#[from] sqlx::migrate::MigrateError),
    #[error("{0}")]
    Io(String),
}

pub type Result<T> = std::result::Result<T, StoreError>;
