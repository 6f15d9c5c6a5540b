//! `sweep doctor` and what damage does to the commands that read: a flipped bit in a frame is
//! refused by `sweep snapshot` and left out of the report; the doctor names every problem with
//! its rows, `--repair` mends what it can, and after a run the results are those of before.

use super::campaign::{assert_doctor_clean, csv, ok, results, scalar, stderr, sweep, sweep_file};
use std::path::Path;

fn sql(db: &Path, statements: &str) {
    super::util::rt().block_on(super::util::execute(db, statements));
}

#[test]
fn the_doctor_finds_and_repairs_damage_and_nothing_good_is_lost() {
    let dir = tempfile::tempdir().unwrap();
    let db = dir.path().join("d.sqlite");
    let f = sweep_file(dir.path(), "doc", "[1]", 150, 1.5);
    ok(sweep(&db).arg("run").arg(&f));
    assert_doctor_clean(&db, "the store");
    let frames = "select job_id, idx, t, n, hex(frame), crc32c from snapshots order by job_id, idx";
    let before = (results(&db), csv(&db, frames));

    // One bit of the last frame of the first job.
    let job = scalar(&db, "select job_id from jobs order by job_id limit 1");
    let idx = scalar(
        &db,
        &format!("select max(idx) from snapshots where job_id = '{job}'"),
    );
    let hex = scalar(
        &db,
        &format!("select hex(frame) from snapshots where job_id = '{job}' and idx = {idx}"),
    );
    let mut bytes: Vec<u8> = (0..hex.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&hex[i..i + 2], 16).unwrap())
        .collect();
    let at = bytes.len() / 3;
    bytes[at] ^= 0x04;
    let flipped: String = bytes.iter().map(|b| format!("{b:02x}")).collect();
    sql(
        &db,
        &format!(
            "update snapshots set frame = x'{flipped}' where job_id = '{job}' and idx = {idx}"
        ),
    );

    let snap = sweep(&db)
        .args(["snapshot", &job, "--out"])
        .arg(dir.path().join("x.xyz"))
        .output()
        .unwrap();
    assert!(!snap.status.success());
    let e = stderr(&snap);
    assert!(
        e.contains(&format!("job {job}: the frame at sample {idx} is damaged")),
        "{e}"
    );
    let rep = ok(sweep(&db)
        .args(["report", "--out"])
        .arg(dir.path().join("report")));
    let e = stderr(&rep);
    assert!(
        e.contains(&format!(
            "warning: job {job}: the frame at sample {idx} is damaged"
        )),
        "{e}"
    );
    assert!(dir.path().join("report/index.html").exists());

    // More damage: a distribution's digit, a done job's fits gone, a checkpoint left for a done
    // job, a claim of a process that is gone, rows of a job that does not exist.
    let (j2, j3, j4) = {
        let ids = csv(&db, "select job_id from jobs order by job_id");
        let ids: Vec<String> = ids.lines().skip(1).map(str::to_string).collect();
        (ids[1].clone(), ids[2].clone(), ids[3].clone())
    };
    sql(&db, &format!(
        "pragma foreign_keys = off;
         update distributions set data = replace(data, '1', '7') where job_id = '{j2}' and kind = 'mass' and idx = 3;
         delete from fits where job_id = '{j2}';
         insert into checkpoints (job_id, next_sample, state, saved_at, crc32c) values ('{j4}', 2, x'00', 'x', {});
         update jobs set state = 'running', claimed_by = 'elsewhere/1/0', heartbeat_at = 0 where job_id = '{j3}';
         insert into checkpoints (job_id, next_sample, state, saved_at) values ('{j3}', 5, x'5357454550', 'before checksums');
         insert into fits (job_id, config_id, name, value) values ('0000000000000000', 'c', 't0', 1.0);",
        crc32c::crc32c(&[0]) as i64
    ));
    let out = sweep(&db).arg("doctor").output().unwrap();
    assert!(!out.status.success(), "problems give exit 1");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    for want in [
        format!("repairable: job {job}: the frame at sample {idx} is damaged"),
        format!("repairable: job {j2}: the distribution \"mass\" at sample 3 is damaged"),
        format!("repairable: job {j2} is done but has no fits"),
        format!("repairable: job {j4} is done but a checkpoint of it is left"),
        format!("repairable: job {j3} is claimed by elsewhere/1/0, which is gone"),
        format!(
            "repairable: job {j3}: the checkpoint is damaged: it does not decode to a state that can be continued"
        ),
        "left: 1 rows of table fits belong to job 0000000000000000, which is not in table jobs"
            .to_string(),
    ] {
        assert!(text.contains(&want), "{want:?} not in\n{text}");
    }
    assert_eq!(text.lines().count(), 7, "{text}");
    assert!(
        stderr(&out).contains("7 problems found, 7 left"),
        "{}",
        stderr(&out)
    );

    let out = sweep(&db).args(["doctor", "--repair"]).output().unwrap();
    assert!(!out.status.success(), "the orphan is left, so still exit 1");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert_eq!(text.matches("repaired: ").count(), 6, "{text}");
    assert!(text.contains("left: 1 rows of table fits"), "{text}");
    let mut recorded: Vec<String> =
        csv(&db, "select job_id, found_by, what, idx, kind from damage")
            .lines()
            .skip(1)
            .map(str::to_string)
            .collect();
    recorded.sort();
    let mut want = vec![
        format!("{job},doctor,frame,{idx},"),
        format!("{j2},doctor,distribution,3,mass"),
        format!("{j3},doctor,checkpoint,,"),
    ];
    want.sort();
    assert_eq!(recorded, want);
    sql(&db, "delete from fits where job_id = '0000000000000000'");
    ok(sweep(&db).arg("run"));
    assert_eq!(
        scalar(&db, "select count(*) from jobs where state = 'done'"),
        "4"
    );
    assert_doctor_clean(&db, "the store");
    assert_eq!(
        (results(&db), csv(&db, frames)),
        before,
        "the repaired store holds the results of before"
    );
    assert_eq!(scalar(&db, "select count(*) from checkpoints"), "0");
}
