//! `sweep query "SELECT ..."`: read-only SQL on the store, as a table, CSV or JSON.

use anyhow::Result;
use std::io::Write;
use std::path::Path;
use sweep::Project;
use sweep::project::{Cell, QueryResult, csv_field};

#[derive(clap::Args, Debug)]
#[command(
    after_help = "Examples:\n  sweep query \"select phi, avg(t0 / t0_theory) from exponents group by phi\"\n  sweep query --csv \"select * from samples where job_id = '...'\" > samples.csv"
)]
pub struct Args {
    /// One SQL statement (the database is opened read-only).
    pub sql: String,
    /// Print CSV (RFC 4180) instead of a table.
    #[arg(long, conflicts_with = "json")]
    pub csv: bool,
    /// Print a JSON array of objects (columns in order).
    #[arg(long)]
    pub json: bool,
}

/// Text of a cell; floats in their shortest round-trip form, so nothing is lost.
pub fn text(c: &Cell) -> String {
    match c {
        Cell::Null => String::new(),
        Cell::Integer(i) => i.to_string(),
        Cell::Real(x) => format!("{x:?}"),
        Cell::Text(s) => s.clone(),
        Cell::Blob(b) => format!("<blob, {} bytes>", b.len()),
    }
}

fn json(c: &Cell) -> serde_json::Value {
    match c {
        Cell::Null => serde_json::Value::Null,
        Cell::Integer(i) => (*i).into(),
        Cell::Real(x) => {
            serde_json::Number::from_f64(*x).map_or(serde_json::Value::Null, Into::into)
        }
        Cell::Text(s) => s.clone().into(),
        Cell::Blob(b) => b
            .iter()
            .map(|x| format!("{x:02x}"))
            .collect::<String>()
            .into(),
    }
}

pub fn write(r: &QueryResult, csv: bool, as_json: bool, w: &mut dyn Write) -> std::io::Result<()> {
    if as_json {
        write!(w, "[")?;
        for (i, row) in r.rows.iter().enumerate() {
            write!(w, "{}{{", if i > 0 { ",\n " } else { "" })?;
            for (k, (name, cell)) in r.columns.iter().zip(row).enumerate() {
                let sep = if k > 0 { "," } else { "" };
                write!(
                    w,
                    "{sep}{}:{}",
                    serde_json::Value::from(name.as_str()),
                    json(cell)
                )?;
            }
            write!(w, "}}")?;
        }
        writeln!(w, "]")?;
    } else if csv {
        let line = |v: Vec<String>| v.join(",");
        writeln!(
            w,
            "{}",
            line(
                r.columns
                    .iter()
                    .map(|c| csv_field(c).into_owned())
                    .collect()
            )
        )?;
        for row in &r.rows {
            writeln!(
                w,
                "{}",
                line(
                    row.iter()
                        .map(|c| csv_field(&text(c)).into_owned())
                        .collect()
                )
            )?;
        }
    } else {
        let mut rows = vec![r.columns.clone()];
        rows.extend(r.rows.iter().map(|row| {
            row.iter()
                .map(|c| match c {
                    Cell::Null => "NULL".to_string(),
                    other => text(other),
                })
                .collect()
        }));
        write!(w, "{}", super::show::align(&rows, 0))?;
        writeln!(w, "({} rows)", r.rows.len())?;
    }
    Ok(())
}

pub fn run(a: Args, db: &Path) -> Result<()> {
    let result = Project::open_read_only(db)?.query(&a.sql)?;
    let stdout = std::io::stdout();
    let mut w = std::io::BufWriter::new(stdout.lock());
    write(&result, a.csv, a.json, &mut w)?;
    w.flush()?;
    Ok(())
}
