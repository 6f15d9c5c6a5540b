//! Opening a store: the file is checked to be a sweep database of a schema this build knows,
//! then migrated. WAL journal, a busy timeout, foreign keys on.

use super::{Result, Store, StoreError};
use sqlx::migrate::Migrator;
use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePoolOptions, SqliteSynchronous};
use sqlx::{ConnectOptions, Connection, SqliteConnection};
use std::path::Path;
use std::str::FromStr;
use std::time::Duration;

/// `PRAGMA application_id` of a sweep database: "SWEP".
pub const APPLICATION_ID: i64 = 0x5357_4550;

static MIGRATOR: Migrator = sqlx::migrate!("./migrations");

/// How long a writer waits for the lock before giving up.
const BUSY_TIMEOUT: Duration = Duration::from_secs(60);

/// The page cache of every connection, in KiB (negative, as SQLite takes it).
macro_rules! cache_kib {
    () => {
        "-65536"
    };
}

fn options(path: &Path) -> SqliteConnectOptions {
    SqliteConnectOptions::new()
        .filename(path)
        .journal_mode(SqliteJournalMode::Wal)
        .synchronous(SqliteSynchronous::Normal)
        .busy_timeout(BUSY_TIMEOUT)
        .foreign_keys(true)
        // 64 MiB of page cache (the default is 2 MiB): the job-id indexes of a 100000-job
        // campaign fit, and planning stays a sequential write.
        .pragma("cache_size", cache_kib!())
}

/// Sets a connection's page cache back to what [`options`] gives it.
pub(super) const CACHE_SIZE: &str = concat!("PRAGMA cache_size = ", cache_kib!());

fn not_sqlite(path: &Path, e: &sqlx::Error) -> StoreError {
    StoreError::NotSqlite {
        path: path.display().to_string(),
        detail: e.to_string(),
    }
}

/// A file's schema version: the newest migration applied to it (0 for none).
pub(super) const SCHEMA_VERSION: &str = "SELECT COALESCE(MAX(version), 0) FROM _sqlx_migrations";

/// The newest schema version this build knows.
pub fn known_version() -> i64 {
    MIGRATOR.iter().map(|m| m.version).max().unwrap_or(0)
}

/// Checks what the file is before anything writes to it. Returns whether it is empty (new).
async fn inspect(conn: &mut SqliteConnection, path: &Path) -> Result<bool> {
    let app: i64 = sqlx::query_scalar("PRAGMA application_id")
        .fetch_one(&mut *conn)
        .await
        .map_err(|e| not_sqlite(path, &e))?;
    let tables: Vec<String> = sqlx::query_scalar(
        "SELECT name FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%' ORDER BY name",
    )
    .fetch_all(&mut *conn)
    .await
    .map_err(|e| not_sqlite(path, &e))?;
    if app != APPLICATION_ID {
        if tables.is_empty() && app == 0 {
            return Ok(true);
        }
        return Err(StoreError::Foreign {
            path: path.display().to_string(),
            tables: if tables.is_empty() {
                format!("none; application_id {app:#x}")
            } else {
                tables.join(", ")
            },
        });
    }
    if !tables.iter().any(|t| t == "_sqlx_migrations") {
        // Ours, but its first migration never finished.
        return Ok(false);
    }
    let found: i64 = sqlx::query_scalar(SCHEMA_VERSION)
        .fetch_one(&mut *conn)
        .await
        .map_err(|e| not_sqlite(path, &e))?;
    if found > known_version() {
        return Err(StoreError::Newer {
            path: path.display().to_string(),
            found,
            known: known_version(),
            version: env!("CARGO_PKG_VERSION"),
        });
    }
    Ok(false)
}

/// Holds an exclusive lock on `<db>.lock` so that two processes never migrate at once.
struct FileLock {
    _file: std::fs::File,
}

impl FileLock {
    fn take(path: &Path) -> Result<FileLock> {
        let lock = path.with_extension(match path.extension() {
            Some(e) => format!("{}.lock", e.to_string_lossy()),
            None => "lock".into(),
        });
        let f = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock)
            .map_err(|source| StoreError::Lock {
                doing: "open",
                path: lock.clone(),
                source,
            })?;
        use std::os::fd::AsRawFd;
        // SAFETY: flock on a descriptor we own; released when the file closes.
        if unsafe { libc::flock(f.as_raw_fd(), libc::LOCK_EX) } != 0 {
            return Err(StoreError::Lock {
                doing: "lock",
                path: lock,
                source: std::io::Error::last_os_error(),
            });
        }
        Ok(FileLock { _file: f })
    }
}

/// Opens (and with `create`, creates) a store for reading and writing, migrating it to the
/// newest schema. Refuses a file that is not a sweep database or is from a newer sweep.
pub async fn open(path: &Path, create: bool) -> Result<Store> {
    if !create && !path.exists() {
        return Err(StoreError::Missing(path.display().to_string()));
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.exists()
    {
        return Err(StoreError::NoFolder(dir.to_path_buf()));
    }
    let _lock = FileLock::take(path)?;
    let opts = options(path).create_if_missing(create);
    let mut conn = opts.connect().await.map_err(|e| not_sqlite(path, &e))?;
    let fresh = inspect(&mut conn, path).await?;
    // Marked as ours before the first migration, so that a file whose migrations were cut short
    // (a full disk) is still known as a sweep database, and migrates on the next open.
    if fresh {
        sqlx::query(sqlx::AssertSqlSafe(format!(
            "PRAGMA application_id = {APPLICATION_ID}"
        )))
        .execute(&mut conn)
        .await?;
    }
    MIGRATOR.run(&mut conn).await?;
    conn.close().await?;
    let pool = SqlitePoolOptions::new()
        .max_connections(4)
        .connect_with(options(path))
        .await?;
    Ok(Store {
        pool,
        path: path.display().to_string(),
    })
}

/// Opens a store read-only (for `sweep query` and `sweep status`): nothing is created or migrated.
pub async fn open_read_only(path: &Path) -> Result<Store> {
    if !path.exists() {
        return Err(StoreError::Missing(path.display().to_string()));
    }
    let opts = SqliteConnectOptions::from_str("sqlite://")
        .map_err(|e| not_sqlite(path, &e))?
        .filename(path)
        .read_only(true)
        .busy_timeout(BUSY_TIMEOUT);
    let mut conn = opts
        .clone()
        .connect()
        .await
        .map_err(|e| not_sqlite(path, &e))?;
    if inspect(&mut conn, path).await? {
        return Err(StoreError::Foreign {
            path: path.display().to_string(),
            tables: "none: an empty database".into(),
        });
    }
    conn.close().await?;
    let pool = SqlitePoolOptions::new()
        .max_connections(2)
        .after_connect(|c, _| {
            Box::pin(async move {
                sqlx::query("PRAGMA query_only = ON").execute(c).await?;
                Ok(())
            })
        })
        .connect_with(opts)
        .await?;
    Ok(Store {
        pool,
        path: path.display().to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on_a_runtime<F: std::future::Future<Output = ()>>(body: F) {
        tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap()
            .block_on(body)
    }

    /// A plain connection to `path`, creating the file.
    async fn plain(path: &Path) -> SqliteConnection {
        SqliteConnectOptions::new()
            .filename(path)
            .create_if_missing(true)
            .connect()
            .await
            .unwrap()
    }

    /// A new store is marked as ours and migrated, so that it opens again, for writing and
    /// for reading; one marked as ours whose migrations were cut short is migrated.
    #[test]
    fn a_new_store_is_marked_as_a_sweep_database_and_opens_again() {
        on_a_runtime(async {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("s.sqlite");
            open(&path, true).await.unwrap().close().await;
            let app: i64 = sqlx::query_scalar("PRAGMA application_id")
                .fetch_one(&mut plain(&path).await)
                .await
                .unwrap();
            assert_eq!(app, APPLICATION_ID);
            open(&path, false).await.unwrap().close().await;
            open_read_only(&path).await.unwrap();
            // Marked as ours, but its first migration was cut short: migrated on this open.
            let cut = dir.path().join("cut.sqlite");
            let mut c = plain(&cut).await;
            sqlx::query(sqlx::AssertSqlSafe(format!(
                "PRAGMA application_id = {APPLICATION_ID}"
            )))
            .execute(&mut c)
            .await
            .unwrap();
            c.close().await.unwrap();
            let s = open(&cut, false).await.unwrap();
            let version: i64 = sqlx::query_scalar(SCHEMA_VERSION)
                .fetch_one(s.pool())
                .await
                .unwrap();
            assert_eq!(version, known_version());
            s.close().await;
        });
    }

    /// Someone else's SQLite file (tables, no application id) is refused by name of its
    /// tables and left as it was: no id written, no migration run. An empty file is new for
    /// writing, and refused for reading.
    #[test]
    fn another_programs_database_is_refused_and_left_as_it_was() {
        on_a_runtime(async {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("people.sqlite");
            let mut c = plain(&path).await;
            sqlx::query("CREATE TABLE people (name TEXT)")
                .execute(&mut c)
                .await
                .unwrap();
            c.close().await.unwrap();
            for e in [
                open(&path, true).await.err(),
                open_read_only(&path).await.err(),
            ] {
                match e {
                    Some(StoreError::Foreign { tables, .. }) => assert_eq!(tables, "people"),
                    other => panic!("expected Foreign, got {other:?}"),
                }
            }
            let mut c = plain(&path).await;
            let app: i64 = sqlx::query_scalar("PRAGMA application_id")
                .fetch_one(&mut c)
                .await
                .unwrap();
            let tables: Vec<String> =
                sqlx::query_scalar("SELECT name FROM sqlite_master WHERE type = 'table'")
                    .fetch_all(&mut c)
                    .await
                    .unwrap();
            assert_eq!((app, tables), (0, vec!["people".to_string()]));
            let empty = dir.path().join("empty.sqlite");
            plain(&empty).await.close().await.unwrap();
            assert!(matches!(
                open_read_only(&empty).await,
                Err(StoreError::Foreign { .. })
            ));
        });
    }

    /// A sweep database whose schema is newer than this build's is refused, for writing and
    /// for reading, with both versions named.
    #[test]
    fn a_store_of_a_newer_schema_is_refused() {
        on_a_runtime(async {
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("s.sqlite");
            open(&path, true).await.unwrap().close().await;
            let future = known_version() + 1;
            sqlx::query(
                "INSERT INTO _sqlx_migrations (version, description, success, checksum, \
                 execution_time) VALUES (?1, 'future', 1, x'00', 0)",
            )
            .bind(future)
            .execute(&mut plain(&path).await)
            .await
            .unwrap();
            for e in [
                open(&path, false).await.err(),
                open_read_only(&path).await.err(),
            ] {
                match e {
                    Some(StoreError::Newer { found, known, .. }) => {
                        assert_eq!((found, known), (future, known_version()))
                    }
                    other => panic!("expected Newer, got {other:?}"),
                }
            }
        });
    }
}
