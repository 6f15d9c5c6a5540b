//! Read-only SQL for users: any SELECT, returned as typed cells in column order.

use super::{Result, Store};
use sqlx::{Column, Row, TypeInfo, ValueRef};

/// One value of a result, with SQLite's storage class.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    Null,
    Integer(i64),
    Real(f64),
    Text(String),
    Blob(Vec<u8>),
}

#[derive(Clone, Debug, PartialEq)]
pub struct QueryResult {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

/// Runs one statement on a read-only store (the connection is `query_only`, so a write is
/// refused by SQLite itself).
pub async fn read_only_query(store: &Store, sql: &str) -> Result<QueryResult> {
    let rows = sqlx::query(sqlx::AssertSqlSafe(sql.to_string()))
        .fetch_all(store.pool())
        .await?;
    let mut columns = vec![];
    if let Some(r) = rows.first() {
        columns = r.columns().iter().map(|c| c.name().to_string()).collect();
    } else {
        // No rows: still name the columns.
        use sqlx::Executor;
        let d = store
            .pool()
            .describe(sqlx::SqlSafeStr::into_sql_str(sqlx::AssertSqlSafe(
                sql.to_string(),
            )))
            .await?;
        columns = d.columns().iter().map(|c| c.name().to_string()).collect();
    }
    let mut out = Vec::with_capacity(rows.len());
    for r in &rows {
        let mut cells = Vec::with_capacity(columns.len());
        for i in 0..r.columns().len() {
            let raw = r.try_get_raw(i)?;
            let cell = if raw.is_null() {
                Cell::Null
            } else {
                match raw.type_info().name() {
                    "INTEGER" | "BOOLEAN" => Cell::Integer(r.try_get(i)?),
                    "REAL" => Cell::Real(r.try_get(i)?),
                    "BLOB" => Cell::Blob(r.try_get(i)?),
                    _ => Cell::Text(r.try_get(i)?),
                }
            };
            cells.push(cell);
        }
        out.push(cells);
    }
    Ok(QueryResult { columns, rows: out })
}
