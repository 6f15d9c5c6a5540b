//! Helpers of the in-process tests: a runtime, planning and running through `sweep::exec`,
//! read-only queries, and raw SQL on a file (to damage or stage a store the way a user or a
//! fault would).

use std::path::Path;
use sweep::exec::{self, RunOptions, StopToken, Summary};
use sweep::store::{Cell, Store, open, read_only_query};

/// A two-thread runtime, as the binary uses.
pub(crate) fn rt() -> tokio::runtime::Runtime {
    tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap()
}

/// The rows of a read-only query.
pub(crate) async fn rows(store: &Store, sql: &str) -> Vec<Vec<Cell>> {
    read_only_query(store, sql).await.unwrap().rows
}

/// Runs SQL on the file with a connection of its own, outside the store.
pub(crate) async fn execute(store_path: &Path, sql: &str) {
    use sqlx::ConnectOptions;
    let mut c = sqlx::sqlite::SqliteConnectOptions::new()
        .filename(store_path)
        .connect()
        .await
        .unwrap();
    sqlx::query(sqlx::AssertSqlSafe(sql.to_string()))
        .execute(&mut c)
        .await
        .unwrap();
}

/// Plans the sweep file into the store.
pub(crate) async fn plan(store: &Store, file: &Path) {
    let c = exec::plan::load(file).unwrap();
    exec::plan::plan(store, &c).await.unwrap();
}

/// A new store at `db` with the campaign of `file` planned in it.
pub(crate) async fn planned(db: &Path, file: &Path) -> Store {
    let store = open(db, true).await.unwrap();
    plan(&store, file).await;
    store
}

/// Runs the store's pending jobs to the end, with no stop request and no progress shown.
pub(crate) async fn run(store: &Store, o: &RunOptions) -> Summary {
    exec::run_campaign(store, o, &StopToken::new(), &mut |_| {})
        .await
        .unwrap()
}

/// A scheduler for dry runs: it writes scripts and never submits.
pub(crate) struct DryRun;

impl sweep::sched::Scheduler for DryRun {
    fn make_script(&self, a: &sweep::sched::TaskArray) -> String {
        format!("# {} tasks\n", a.tasks)
    }
    fn submit(&self, _: &Path) -> Result<String, sweep::sched::SchedError> {
        panic!("a dry run submits nothing")
    }
    fn queue(&self, _: &[&str]) -> Result<Vec<sweep::sched::TaskState>, sweep::sched::SchedError> {
        Ok(vec![])
    }
}

/// Submit options of a dry run of the campaign in one task, its shards in `shards`.
pub(crate) fn one_task_dry_run(campaign: &str, shards: &Path) -> exec::submit::SubmitOptions {
    exec::submit::SubmitOptions {
        campaign: Some(campaign.into()),
        tasks: Some(1),
        jobs_per_task: None,
        partition: None,
        time: "01:00:00".into(),
        cpus_per_task: Some(1),
        threads_per_job: None,
        max_array_size: 1000,
        checkpoint_every: 60.0,
        missing: false,
        dry_run: true,
        shard_dir: Some(shards.to_path_buf()),
        exe: "/bin/true".into(),
    }
}

/// A test's outside tool or right is missing: under `CI=true` a failure, elsewhere a loud
/// warning (the caller then returns without its check).
pub(crate) fn tool_missing(msg: &str) {
    if std::env::var("CI").is_ok_and(|v| v == "true") {
        panic!("{msg} (CI=true: this is a failure)");
    }
    super::slurm::shout(msg);
}

/// The Python of the readers' environment in `$var` (default `target/DEFAULT`), if `imports`
/// import there (the environments of scripts/install-*-readers.sh).
pub(crate) fn python_env(var: &str, default: &str, imports: &str) -> Option<std::path::PathBuf> {
    let venv = std::env::var_os(var)
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| {
            std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("target")
                .join(default)
        });
    let python = venv.join("bin/python");
    let ok = std::process::Command::new(&python)
        .args(["-c", imports])
        .output()
        .is_ok_and(|o| o.status.success());
    ok.then_some(python)
}
