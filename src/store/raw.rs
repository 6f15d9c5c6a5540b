//! Reads through SQLite's C API on one of the pool's connections, for the reads whose cost is
//! per row (the export's millions of rows). sqlx hands every row from its worker thread to the
//! caller through a channel and decodes each value into an owned one; here a row is read in
//! place, and a text value is lent, not copied. sqlx locks the connection's handle away from its
//! worker for the time of the read ([`sqlx::sqlite::SqliteConnection::lock_handle`]).
//!
//! `libsqlite3-sys` is pinned to the version sqlx links, so both speak to one SQLite.

use super::{Result, Store, StoreError};
use libsqlite3_sys as ffi;
use std::ffi::{CStr, c_int};
use std::marker::PhantomData;
use std::ptr::NonNull;

/// A parameter of a statement, bound as `?1`, `?2`, ... in order.
#[derive(Clone, Copy, Debug)]
pub(super) enum Bind<'a> {
    Text(&'a str),
    Integer(i64),
    Real(f64),
}

/// The row at hand: its values are read by column, as the class the caller expects (SQLite
/// converts a value of another class as `sqlite3_column_*` define). What a row lends lives
/// until the next row.
pub(super) struct Row<'s> {
    stmt: NonNull<ffi::sqlite3_stmt>,
    sql: &'s str,
    _row: PhantomData<&'s ()>,
}

impl Row<'_> {
    fn is_null(&self, i: usize) -> bool {
        // SAFETY: the statement is live and stepped onto a row; an index past the columns reads
        // as NULL.
        unsafe { ffi::sqlite3_column_type(self.stmt.as_ptr(), i as c_int) == ffi::SQLITE_NULL }
    }

    pub(super) fn integer(&self, i: usize) -> Option<i64> {
        // SAFETY: as in `is_null`.
        (!self.is_null(i))
            .then(|| unsafe { ffi::sqlite3_column_int64(self.stmt.as_ptr(), i as c_int) })
    }

    pub(super) fn real(&self, i: usize) -> Option<f64> {
        // SAFETY: as in `is_null`.
        (!self.is_null(i))
            .then(|| unsafe { ffi::sqlite3_column_double(self.stmt.as_ptr(), i as c_int) })
    }

    /// The value as UTF-8 text (an error names the statement if it is not valid UTF-8).
    pub(super) fn text(&self, i: usize) -> Result<Option<&str>> {
        if self.is_null(i) {
            return Ok(None);
        }
        // SAFETY: `sqlite3_column_text` then `sqlite3_column_bytes`, in this order, give the
        // value's UTF-8 bytes, which stay valid until the statement steps or is finalized: the
        // borrow of `self` ends before either (a `Row` borrows the cursor that steps).
        let bytes = unsafe {
            let p = ffi::sqlite3_column_text(self.stmt.as_ptr(), i as c_int);
            let n = ffi::sqlite3_column_bytes(self.stmt.as_ptr(), i as c_int);
            if p.is_null() {
                // Not NULL yet no text: an empty value, unless SQLite ran out of memory.
                let db = ffi::sqlite3_db_handle(self.stmt.as_ptr());
                if ffi::sqlite3_errcode(db) != ffi::SQLITE_NOMEM {
                    return Ok(Some(""));
                }
                return Err(StoreError::Raw {
                    code: ffi::SQLITE_NOMEM,
                    message: format!("column {i} could not be read as text (out of memory)"),
                    sql: first_line(self.sql),
                });
            }
            std::slice::from_raw_parts(p, n as usize)
        };
        std::str::from_utf8(bytes)
            .map(Some)
            .map_err(|e| StoreError::Raw {
                code: ffi::SQLITE_MISMATCH,
                message: format!("column {i} is not UTF-8 text: {e}"),
                sql: first_line(self.sql),
            })
    }
}

fn first_line(sql: &str) -> String {
    let line = sql.trim().lines().next().unwrap_or("");
    line.chars().take(80).collect()
}

/// A prepared statement, finalized when dropped.
struct Statement(NonNull<ffi::sqlite3_stmt>);

impl Drop for Statement {
    fn drop(&mut self) {
        // SAFETY: the statement was prepared on a handle still locked by the caller, and is
        // finalized once.
        unsafe { ffi::sqlite3_finalize(self.0.as_ptr()) };
    }
}

fn error(db: *mut ffi::sqlite3, code: c_int, sql: &str) -> StoreError {
    // SAFETY: `sqlite3_errmsg` returns a NUL-terminated string owned by the handle, copied out
    // before anything else runs on it.
    let message = unsafe { CStr::from_ptr(ffi::sqlite3_errmsg(db)) }
        .to_string_lossy()
        .into_owned();
    StoreError::Raw {
        code,
        message,
        sql: first_line(sql),
    }
}

/// A connection's handle, locked away from sqlx's worker while it is held.
pub(super) struct Handle<'c> {
    _guard: sqlx::sqlite::LockedSqliteHandle<'c>,
    db: NonNull<ffi::sqlite3>,
}

impl Handle<'_> {
    /// Runs statements that return no rows (`BEGIN`, `COMMIT`).
    pub(super) fn exec(&self, sql: &str) -> Result<()> {
        let mut c = self.prepare(sql, &[])?;
        while c.next()?.is_some() {}
        Ok(())
    }

    /// Prepares `sql` (one statement) with `binds` as `?1`, `?2`, ...
    pub(super) fn prepare<'h>(&'h self, sql: &'h str, binds: &[Bind<'_>]) -> Result<Cursor<'h>> {
        let db = self.db.as_ptr();
        let stmt = prepare(db, sql)?;
        for (k, b) in binds.iter().enumerate() {
            let at = (k + 1) as c_int;
            // SAFETY: the statement is live; SQLITE_TRANSIENT makes SQLite copy the text.
            let rc = unsafe {
                match *b {
                    Bind::Text(s) => ffi::sqlite3_bind_text(
                        stmt.0.as_ptr(),
                        at,
                        s.as_ptr().cast(),
                        s.len() as c_int,
                        ffi::SQLITE_TRANSIENT(),
                    ),
                    Bind::Integer(i) => ffi::sqlite3_bind_int64(stmt.0.as_ptr(), at, i),
                    Bind::Real(x) => ffi::sqlite3_bind_double(stmt.0.as_ptr(), at, x),
                }
            };
            if rc != ffi::SQLITE_OK {
                return Err(error(db, rc, sql));
            }
        }
        Ok(Cursor {
            stmt,
            db: self.db,
            sql,
            done: false,
        })
    }
}

/// A statement being stepped through its rows.
pub(super) struct Cursor<'h> {
    stmt: Statement,
    db: NonNull<ffi::sqlite3>,
    sql: &'h str,
    done: bool,
}

impl Cursor<'_> {
    /// The next row, or `None` after the last.
    pub(super) fn next(&mut self) -> Result<Option<Row<'_>>> {
        if self.done {
            return Ok(None);
        }
        // SAFETY: the statement is live and only this thread steps it; the row lent before is
        // no longer borrowed (`next` takes `&mut self`).
        let rc = unsafe { ffi::sqlite3_step(self.stmt.0.as_ptr()) };
        match rc {
            ffi::SQLITE_ROW => Ok(Some(Row {
                stmt: self.stmt.0,
                sql: self.sql,
                _row: PhantomData,
            })),
            ffi::SQLITE_DONE => {
                self.done = true;
                Ok(None)
            }
            _ => Err(error(self.db.as_ptr(), rc, self.sql)),
        }
    }
}

impl Store {
    /// Runs `read` on one of the pool's connections, its handle locked for the time of the
    /// call. The calling thread does the reading: it blocks, as a long `fetch` would have kept
    /// it busy.
    pub(super) async fn with_raw<T, E: From<StoreError>>(
        &self,
        read: impl FnOnce(&Handle<'_>) -> std::result::Result<T, E>,
    ) -> std::result::Result<T, E> {
        let mut conn = self.pool().acquire().await.map_err(StoreError::from)?;
        let mut guard = conn.lock_handle().await.map_err(StoreError::from)?;
        let db = guard.as_raw_handle();
        let handle = Handle { _guard: guard, db };
        read(&handle)
    }

    /// Runs one read-only statement with `binds` and hands each row to `each`, in order; returns
    /// the rows read.
    pub(super) async fn each_raw_row<E: From<StoreError>>(
        &self,
        sql: &str,
        binds: &[Bind<'_>],
        mut each: impl FnMut(&Row<'_>) -> std::result::Result<(), E>,
    ) -> std::result::Result<u64, E> {
        self.with_raw(|h| {
            let mut rows = h.prepare(sql, binds)?;
            let mut count = 0u64;
            while let Some(row) = rows.next()? {
                each(&row)?;
                count += 1;
            }
            Ok(count)
        })
        .await
    }
}

fn prepare(db: *mut ffi::sqlite3, sql: &str) -> Result<Statement> {
    let mut stmt = std::ptr::null_mut();
    // SAFETY: `db` is a live handle locked by the caller; the text is passed with its length,
    // and SQLite writes the prepared statement (or NULL) to `stmt`.
    let rc = unsafe {
        ffi::sqlite3_prepare_v2(
            db,
            sql.as_ptr().cast(),
            sql.len() as c_int,
            &mut stmt,
            std::ptr::null_mut(),
        )
    };
    if rc != ffi::SQLITE_OK {
        return Err(error(db, rc, sql));
    }
    NonNull::new(stmt)
        .map(Statement)
        .ok_or_else(|| StoreError::Raw {
            code: ffi::SQLITE_MISUSE,
            message: "the statement is empty".into(),
            sql: first_line(sql),
        })
}
