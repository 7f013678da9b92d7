//! A study on a real Slurm cluster: `granular slurm` writes the scripts, `submit.sh`
//! submits a 3-task job array and the dependent merge, one task is requeued while it
//! runs (as a preemption would) and must resume its shard, and the merged tables must
//! equal a direct run of the same configuration bit for bit.
//!
//! Needs `sbatch` on PATH and a controller that answers (`.ci/slurm-up` starts a
//! single-node cluster and prints the `SLURM_CONF` to export). Without them the test
//! says why and passes, unless `GRANULAR_REQUIRE_SLURM=1` (set by `.ci/run`), which
//! makes it fail instead. `GRANULAR_SLURM_PARTITION` picks a partition;
//! `GRANULAR_SLURM_TESTDIR` a directory the nodes see (default: the system temp dir,
//! right for a single-node cluster).

#![allow(clippy::unwrap_used)]

mod util;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};
use util::{GRANULAR, assert_same_tables, granular, manifest, stderr};

/// Runs a Slurm command with a deadline; `None` if it cannot start or takes too long.
fn slurm(cmd: &str, args: &[&str]) -> Option<(bool, String)> {
    let mut child = Command::new(cmd)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .ok()?;
    let start = Instant::now();
    loop {
        if child.try_wait().ok()?.is_some() {
            let o = child.wait_with_output().ok()?;
            let text = format!(
                "{}{}",
                String::from_utf8_lossy(&o.stdout),
                String::from_utf8_lossy(&o.stderr)
            );
            return Some((o.status.success(), text));
        }
        if start.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            let _ = child.wait();
            return None;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Why Slurm cannot be used here, if it cannot.
fn unavailable() -> Option<String> {
    let on_path = std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join("sbatch").is_file()));
    if !on_path {
        return Some("no sbatch on PATH".into());
    }
    match slurm("scontrol", &["ping"]) {
        Some((_, out)) if out.contains("is UP") => {}
        Some((_, out)) => {
            return Some(format!(
                "no responding Slurm controller (scontrol ping: {}); start one with .ci/slurm-up and export its SLURM_CONF",
                out.split_whitespace().collect::<Vec<_>>().join(" ")
            ));
        }
        None => return Some("scontrol ping did not answer".into()),
    }
    match slurm("sinfo", &["-h", "-o", "%T"]) {
        Some((true, out))
            if out
                .lines()
                .any(|l| matches!(l.trim(), "idle" | "mixed" | "allocated")) => {}
        Some((_, out)) => return Some(format!("no usable node (sinfo: {})", out.trim())),
        None => return Some("sinfo did not answer".into()),
    }
    None
}

/// Cancels the jobs when the test ends, however it ends.
struct Jobs(Vec<String>);

impl Drop for Jobs {
    fn drop(&mut self) {
        if !self.0.is_empty() {
            let ids: Vec<&str> = self.0.iter().map(String::as_str).collect();
            let _ = slurm("scancel", &ids);
        }
    }
}

/// `JobState=...` of a job (the first, for an array), or `None` once Slurm forgot it.
fn job_state(id: &str) -> Option<String> {
    let (ok, out) = slurm("scontrol", &["show", "job", "-o", id])?;
    if !ok {
        return None;
    }
    out.split_whitespace()
        .find_map(|w| w.strip_prefix("JobState="))
        .map(str::to_string)
}

/// Realizations done in a shard, from its state files.
fn shard_done(dir: &Path) -> u64 {
    let Ok(entries) = std::fs::read_dir(dir.join("state")) else {
        return 0;
    };
    entries
        .flatten()
        .filter(|e| e.path().extension().is_some_and(|x| x == "acc"))
        .filter_map(|e| std::fs::read(e.path()).ok())
        .filter_map(|b| granular_observe::state::CaseState::decode(&b).ok())
        .map(|s| s.done.len())
        .sum()
}

fn diagnostics(study: &Path) -> String {
    let mut out = String::new();
    if let Some((_, q)) = slurm("squeue", &["-a"]) {
        out.push_str(&format!("squeue:\n{q}\n"));
    }
    if let Ok(logs) = std::fs::read_dir(study.join("logs")) {
        for l in logs.flatten() {
            let text = std::fs::read_to_string(l.path()).unwrap_or_default();
            out.push_str(&format!("{}:\n{text}\n", l.path().display()));
        }
    }
    out
}

#[test]
fn study_on_slurm_with_a_requeued_task_equals_a_direct_run() {
    if let Some(why) = unavailable() {
        if std::env::var("GRANULAR_REQUIRE_SLURM").is_ok_and(|v| v == "1") {
            panic!("GRANULAR_REQUIRE_SLURM=1 but Slurm is not usable: {why}");
        }
        eprintln!("skipping the Slurm test: {why}");
        return;
    }
    let base =
        std::env::var_os("GRANULAR_SLURM_TESTDIR").map_or_else(std::env::temp_dir, Into::into);
    let tmp = tempfile::tempdir_in(base).unwrap();
    let t = tmp.path();
    // 3 tasks of 15 realizations x 2 cases, a few seconds each on one CPU
    std::fs::write(t.join("study.toml"), util::study("slurm", 4000, 45, 256)).unwrap();
    let mut args = vec![
        "slurm",
        "study.toml",
        "--tasks",
        "3",
        "--out",
        "study",
        "--time",
        "00:10:00",
        "--checkpoint-seconds",
        "0.1",
        "--binary",
        GRANULAR,
    ];
    let partition = std::env::var("GRANULAR_SLURM_PARTITION").ok();
    if let Some(p) = &partition {
        args.extend(["--partition", p]);
    }
    let o = granular(t, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    let study = t.join("study");

    let started = Instant::now();
    let o = Command::new(study.join("submit.sh")).output().unwrap();
    assert!(o.status.success(), "submit.sh: {}", stderr(&o));
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    let id = |key: &str| {
        out.lines()
            .find_map(|l| l.strip_prefix(key))
            .unwrap_or_else(|| panic!("submit.sh printed no {key}: {out}"))
            .trim()
            .to_string()
    };
    let (array, merge) = (id("array_job="), id("merge_job="));
    let _jobs = Jobs(vec![array.clone(), merge.clone()]);

    // requeue task 0 once it has saved some but not all of its realizations
    let shard0 = study.join("shards/0");
    let task0 = format!("{array}_0");
    loop {
        let done = shard_done(&shard0);
        if done > 0 {
            assert!(done < 30, "task 0 finished before it could be requeued");
            break;
        }
        assert!(
            started.elapsed() < Duration::from_secs(600),
            "task 0 saved nothing in 600 s\n{}",
            diagnostics(&study)
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let (ok, text) = slurm("scontrol", &["requeue", &task0]).expect("scontrol answers");
    assert!(ok, "scontrol requeue {task0}: {text}");

    // wait for the merge job (it runs once every task succeeded)
    let merged = study.join("merged");
    loop {
        let state = job_state(&merge);
        match state.as_deref() {
            Some("COMPLETED") => break,
            Some("PENDING" | "RUNNING" | "CONFIGURING" | "COMPLETING") => {}
            None if merged.join("manifest.json").exists() => break,
            other => panic!("merge job {merge} is {other:?}\n{}", diagnostics(&study)),
        }
        assert!(
            started.elapsed() < Duration::from_secs(1200),
            "the study did not finish in 1200 s\n{}",
            diagnostics(&study)
        );
        std::thread::sleep(Duration::from_millis(250));
    }
    let slurm_seconds = started.elapsed().as_secs_f64();

    // the requeued task resumed its shard instead of starting over or failing
    let m = manifest(&shard0);
    let kinds: Vec<&str> = m["sessions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["run", "resume"], "{m}");
    let log = std::fs::read_to_string(study.join("logs/shard-0.out")).unwrap();
    assert!(log.contains("restart 1"), "{log}");
    for i in 0..3 {
        assert_eq!(
            manifest(&study.join(format!("shards/{i}")))["status"],
            "complete"
        );
    }
    assert_eq!(manifest(&merged)["status"], "complete");

    let o = granular(
        t,
        &["run", "study.toml", "--out", "direct", "--threads", "2"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_tables(&t.join("direct"), &merged);
    eprintln!("Slurm study with a requeued task: {slurm_seconds:.1} s from submission to merge");
}
