//! The `granular` binary, run as a user would, in temporary directories.

#![allow(clippy::unwrap_used)]

mod util;

use std::path::Path;
use std::process::Command;
use util::{assert_same_tables, granular, manifest, stderr, stdout};

const SMALL: &str = r#"
version = 1
name = "small"
[system]
n = 300
[dynamics]
law = "step"
r0 = 0.1
delta = 0.01
[ensemble]
realizations = 4
seed = 5
blocks = 2
[observe]
times = { kind = "powers_of_two", t_max = 16 }
"#;

#[test]
fn simulate_json_reports_counts_speed_and_energy() {
    let tmp = tempfile::tempdir().unwrap();
    let o = granular(
        tmp.path(),
        &["simulate", "--n", "2000", "--t-max", "64", "--json"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let get = |k: &str| v[k].as_f64().unwrap_or_else(|| panic!("missing {k}"));
    assert_eq!(get("collisions"), get("elastic") + get("inelastic"));
    assert!(
        get("collisions") > 0.0 && get("wall_seconds") > 0.0 && get("collisions_per_second") > 0.0
    );
    let times: Vec<f64> = v["times"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(times, vec![1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0]);
    let energy: Vec<f64> = v["energy"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert!(energy.windows(2).all(|w| w[1] <= w[0]), "{energy:?}");
    // the engines agree on the counts
    let r = granular(
        tmp.path(),
        &[
            "simulate",
            "--n",
            "2000",
            "--t-max",
            "64",
            "--json",
            "--engine",
            "reference",
        ],
    );
    let w: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
    assert_eq!(v["collisions"], w["collisions"]);
    assert_eq!(v["energy"], w["energy"]);
}

#[test]
fn run_writes_a_run_directory_whose_config_runs_again() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("small.toml"), SMALL).unwrap();
    let o = granular(
        tmp.path(),
        &["run", "small.toml", "--out", "a", "--threads", "2"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    // a finished run says what to do next with its directory
    let text = stdout(&o);
    assert!(text.contains("next: granular analyze a "), "{text}");
    assert!(text.contains("granular figures a "), "{text}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("a/manifest.json")).unwrap())
            .unwrap();
    assert_eq!(m["status"], "complete");
    assert_eq!(m["cases"][0]["name"], "delta_0.01");
    assert_eq!(m["cases"][0]["realizations_done"], 4);
    assert!(m["program"]["git_revision"].is_string());
    // the build id: 16 hex digits, the same for every run of this binary
    let build = m["program"]["build"].as_str().unwrap();
    assert!(
        build.len() == 16 && build.bytes().all(|b| b.is_ascii_hexdigit()),
        "{build}"
    );
    assert!(
        m["program"]["toolchain"]
            .as_str()
            .unwrap()
            .starts_with("rustc ")
    );
    let o = granular(
        tmp.path(),
        &["run", "a/config.toml", "--out", "b", "--threads", "1"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for f in ["energy", "sigma", "cluster_number_binned", "transitions"] {
        let p = format!("tables/delta_0.01/{f}.csv");
        assert_eq!(
            std::fs::read(tmp.path().join("a").join(&p)).unwrap(),
            std::fs::read(tmp.path().join("b").join(&p)).unwrap()
        );
    }
    // running into an existing run is refused and changes nothing
    let before = std::fs::read(tmp.path().join("a/manifest.json")).unwrap();
    let o = granular(tmp.path(), &["run", "small.toml", "--out", "a"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("already a run directory"));
    assert_eq!(
        before,
        std::fs::read(tmp.path().join("a/manifest.json")).unwrap()
    );
    // a complete run resumes to nothing new, named either way
    let ways: [&[&str]; 2] = [
        &["run", "--resume", "a"],
        &["run", "--out", "a", "--resume"],
    ];
    for args in ways {
        let o = granular(tmp.path(), args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        assert!(
            stdout(&o).contains("done: the run was already complete"),
            "{args:?}"
        );
    }
    let o = granular(tmp.path(), &["status", "a"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stdout(&o), "a: complete: delta_0.01 4/4\n");
}

#[test]
fn bad_input_is_one_line_exit_2_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let cases: Vec<(String, &str)> = vec![
        (
            SMALL.replace("seed = 5", "seed = 5\nsed = 4"),
            "unknown field `sed`",
        ),
        (
            SMALL.replace("r0 = 0.1", "r0 = 2"),
            "dynamics.r0 = 2 is out of range",
        ),
        (
            SMALL.replace("n = 300", "n = 1"),
            "system.n = 1 is out of range",
        ),
    ];
    for (k, (text, want)) in cases.iter().enumerate() {
        let name = format!("bad{k}.toml");
        std::fs::write(tmp.path().join(&name), text).unwrap();
        let o = granular(tmp.path(), &["run", &name, "--out", "out"]);
        assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
        let e = stderr(&o);
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.contains(want), "{name}: {e}");
        assert!(!tmp.path().join("out").exists(), "{name} wrote output");
    }
    std::fs::create_dir(tmp.path().join("notarun")).unwrap();
    std::fs::write(tmp.path().join("small.toml"), SMALL).unwrap();
    let o = granular(tmp.path(), &["run", "small.toml", "--out", "notarun"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("exists and is not a run directory"));
    let o = granular(tmp.path(), &["run", "missing.toml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("missing.toml: cannot read"));
}

#[test]
fn collapse_is_an_error_not_a_hang() {
    let tmp = tempfile::tempdir().unwrap();
    let o = granular(
        tmp.path(),
        &[
            "simulate", "--n", "100", "--law", "constant", "--r", "0.5", "--t-max", "1000000",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("inelastic collapse"), "{}", stderr(&o));
}

/// Runs `granular run` into `out`, which must succeed.
fn run_ok(dir: &Path, args: &[&str]) {
    let o = granular(dir, args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
}

#[test]
fn merged_shards_equal_one_run_bitwise() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    std::fs::write(t.join("s.toml"), util::study("m", 300, 7, 16)).unwrap();
    run_ok(t, &["run", "s.toml", "--out", "whole", "--threads", "1"]);
    for i in 0..3 {
        let shard = format!("{i}/3");
        let out = format!("part{i}");
        run_ok(
            t,
            &[
                "run",
                "s.toml",
                "--shard",
                &shard,
                "--out",
                &out,
                "--threads",
                "2",
            ],
        );
        let m = manifest(&t.join(&out));
        assert_eq!(m["realizations"]["shard"]["index"], i);
    }
    // a shard's next step is the merge
    let o = granular(t, &["run", "--resume", "part1"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("next: when all 3 shards are done, granular merge"),
        "{}",
        stdout(&o)
    );
    // in any order
    let o = granular(t, &["merge", "part2", "part0", "part1", "--out", "all"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("merged 3 run directories into all"));
    assert_same_tables(&t.join("whole"), &t.join("all"));
    let m = manifest(&t.join("all"));
    assert_eq!(m["status"], "complete");
    assert_eq!(m["realizations"]["range"], serde_json::json!([0, 7]));
    assert_eq!(m["fingerprint"], manifest(&t.join("whole"))["fingerprint"]);
    // the merged directory is a run like any other: it resumes to nothing new
    let o = granular(t, &["run", "--resume", "all"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_same_tables(&t.join("whole"), &t.join("all"));
    // and a merge of one complete run is that run
    run_ok(t, &["merge", "whole", "--out", "again"]);
    assert_same_tables(&t.join("whole"), &t.join("again"));
}

#[test]
fn slurm_scripts_run_without_slurm_and_merge_to_one_run() {
    // the generated scripts are plain bash: run each array task by hand with the
    // variables Slurm would set, then the merge, and compare with a direct run
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    std::fs::write(t.join("s.toml"), util::study("sl", 300, 5, 16)).unwrap();
    let o = granular(
        t,
        &[
            "slurm",
            "s.toml",
            "--tasks",
            "3",
            "--out",
            "study",
            "--time",
            "00:10:00",
            "--partition",
            "debug",
            "--cpus-per-task",
            "2",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let study = t.join("study").canonicalize().unwrap();
    let array = std::fs::read_to_string(study.join("array.sbatch")).unwrap();
    for line in [
        "#SBATCH --array=0-2",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --time=00:10:00",
        "#SBATCH --partition=debug",
        "#SBATCH --requeue",
        "#SBATCH --open-mode=append",
        &format!("#SBATCH --output={}/logs/shard-%a.out", study.display()),
    ] {
        assert!(
            array.lines().any(|l| l == line),
            "array.sbatch lacks {line}"
        );
    }
    let submit = std::fs::read_to_string(study.join("submit.sh")).unwrap();
    assert!(
        submit.contains("--dependency=afterok:\"$array\""),
        "{submit}"
    );
    for f in ["array.sbatch", "merge.sbatch", "submit.sh"] {
        let ok = Command::new("bash")
            .arg("-n")
            .arg(study.join(f))
            .status()
            .unwrap();
        assert!(ok.success(), "{f} is not valid bash");
    }
    // a task outside Slurm is refused
    let o = Command::new("bash")
        .arg(study.join("array.sbatch"))
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(stderr(&o).contains("not a Slurm array task"));
    let task = |i: u32, restart: u32| {
        let o = Command::new("bash")
            .arg(study.join("array.sbatch"))
            .env("SLURM_ARRAY_TASK_ID", i.to_string())
            .env("SLURM_CPUS_PER_TASK", "2")
            .env("SLURM_RESTART_COUNT", restart.to_string())
            .output()
            .unwrap();
        assert!(o.status.success(), "task {i}: {}", stderr(&o));
    };
    for i in 0..3 {
        task(i, 0);
    }
    // a requeued task continues its shard (here: finds it complete)
    task(1, 1);
    let m = manifest(&study.join("shards/1"));
    let kinds: Vec<_> = m["sessions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["kind"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(kinds, ["run", "resume"]);
    let o = Command::new("bash")
        .arg(study.join("merge.sbatch"))
        .output()
        .unwrap();
    assert!(o.status.success(), "merge: {}", stderr(&o));
    run_ok(t, &["run", "s.toml", "--out", "direct"]);
    assert_same_tables(&t.join("direct"), &study.join("merged"));
    let o = granular(t, &["status", "study"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.starts_with("study: 3 task(s): 3 complete, 0 in progress or stopped, 0 not started; merged: complete"),
        "{text}"
    );
}

#[test]
fn bare_resume_flag_was_refused_by_clap() {
    // `--resume` without a value parsed as an empty path, which clap refuses
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    std::fs::write(t.join("s.toml"), SMALL).unwrap();
    let o = granular(
        t,
        &["run", "s.toml", "--out", "r", "--resume", "--threads", "1"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(manifest(&t.join("r"))["status"], "complete");
}

/// A run directory `r` of two cases with 6 realizations each, in a new temporary
/// directory.
fn thin_run() -> tempfile::TempDir {
    let tmp = tempfile::tempdir().unwrap();
    let text = SMALL
        .replace("delta = 0.01", "delta = [0.01, 0.02]")
        .replace("realizations = 4", "realizations = 6")
        .replace("t_max = 16", "t_max = 64");
    std::fs::write(tmp.path().join("s.toml"), text).unwrap();
    let o = granular(tmp.path(), &["run", "s.toml", "--out", "r"]);
    assert!(o.status.success(), "{}", stderr(&o));
    tmp
}

const THIN: &str = "granular: warning: case delta_0.01: 6 realizations, fewer than the 10";

#[test]
fn analyze_and_figures_read_a_run_directory() {
    let tmp = thin_run();
    let o = granular(tmp.path(), &["analyze", "r"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("2 jackknife replicas"),
        "{}",
        stderr(&o)
    );
    // 6 realizations per case, fewer than the 10 a per-realization point needs: said
    // once per case, and the run is complete, so nothing about its status
    assert!(stderr(&o).contains(THIN), "{}", stderr(&o));
    assert!(!stderr(&o).contains("status"), "{}", stderr(&o));
    let a: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(tmp.path().join("r/analysis.json")).unwrap())
            .unwrap();
    assert_eq!(a["replicas"], 2);
    assert_eq!(
        a["warnings"].as_array().unwrap().len(),
        2,
        "{}",
        a["warnings"]
    );
    assert!(
        a["rows"]
            .as_array()
            .unwrap()
            .iter()
            .any(|r| r["id"] == "x1")
    );
    let report = std::fs::read_to_string(tmp.path().join("r/report.md")).unwrap();
    assert!(report.contains("x1"));
    // the master equation integrated for both cases from t0 = 1, 4, 16 (t <= 64), with
    // errors from the two replicas; it starts on the measurement
    assert!(
        report.contains("## Does the master equation close?"),
        "{report}"
    );
    let me = &a["master_equation"];
    let closures = me["closures"].as_array().unwrap();
    assert_eq!(closures.len(), 6, "{me}");
    assert_eq!(me["replicas"], 2);
    let first = &closures[0]["points"][0];
    assert_eq!(first["mass"]["value"], 0.0);
    assert_eq!(first["count_ratio"]["value"], 1.0);
    let later = &closures[0]["points"][4];
    assert!(later["mass"]["value"].as_f64().unwrap() > 0.0, "{later}");
    assert!(later["mass"]["se"].is_number(), "{later}");
    let o = granular(tmp.path(), &["figures", "r"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains(THIN), "{}", stderr(&o));
    let figs: Vec<_> = std::fs::read_dir(tmp.path().join("r/figures"))
        .unwrap()
        .collect();
    assert!(figs.len() >= 20, "{} figure files", figs.len());
    // not a run directory: exit 2, one line
    std::fs::create_dir(tmp.path().join("empty")).unwrap();
    for cmd in ["analyze", "figures"] {
        let o = granular(tmp.path(), &[cmd, "empty"]);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {}", stderr(&o));
        assert_eq!(stderr(&o).lines().count(), 1);
    }
}

/// `analyze` says when a run is not complete, and finishes its work when its reader
/// closes standard output, or standard output and standard error.
#[test]
fn analyze_warns_of_an_unfinished_run_and_outlives_its_reader() {
    let tmp = thin_run();
    // a run that is not complete is named as such
    let mut m = manifest(&tmp.path().join("r"));
    m["status"] = "interrupted".into();
    let path = tmp.path().join("r/manifest.json");
    std::fs::write(&path, serde_json::to_string(&m).unwrap()).unwrap();
    let o = granular(tmp.path(), &["analyze", "r"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("granular: warning: the run's status is 'interrupted', not complete"),
        "{}",
        stderr(&o)
    );
    m["status"] = "complete".into();
    std::fs::write(&path, serde_json::to_string(&m).unwrap()).unwrap();
    // standard output closed by its reader (`| head`): the analysis is still written,
    // exit 0, no panic; and standard error closed too (`2>&1 | head`): its lines are
    // dropped, exit 0
    for close_stderr in [false, true] {
        std::fs::remove_file(tmp.path().join("r/analysis.json")).unwrap();
        let mut child = Command::new(util::GRANULAR)
            .args(["analyze", "r"])
            .current_dir(tmp.path())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        if close_stderr {
            drop(child.stderr.take());
        }
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{:?}: {}", o.status, stderr(&o));
        assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
        assert!(tmp.path().join("r/analysis.json").exists());
    }
}

/// The projection of a study given by its file: its cases, system, seed, realizations
/// and last time; the core-hours are the seconds of one realization of every case
/// times the realizations; the engines see the same collisions.
#[test]
fn bench_projection_prices_a_study_file() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("s.toml"),
        util::study("priced", 400, 1500, 32),
    )
    .unwrap();
    let o = granular(
        tmp.path(),
        &[
            "bench",
            "--projection",
            "--config",
            "s.toml",
            "--engine",
            "fast",
            "--engine",
            "hybrid",
            "--phase-at",
            "8",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p = &v["projection"];
    assert_eq!(p["study"], "priced");
    assert_eq!(p["source"], "s.toml");
    assert_eq!(p["realizations"], 1500);
    // the schedule's last time: powers of two up to 32, and 33 for the rates at 32
    assert_eq!(p["t_max"], 33.0);
    let names: Vec<&str> = p["cases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["delta_0.01", "delta_0.05"]);
    assert_eq!(p["cases"][1]["law"]["delta"], 0.05);
    for (c, case) in p["comparisons"].as_array().unwrap().iter().zip(&names) {
        let w = &c["workload"];
        assert_eq!(w["initial"]["n"], 400);
        assert_eq!(w["seed"], 11);
        assert_eq!(w["realization"], 0);
        assert_eq!(w["t_max"], 33.0);
        assert_eq!(
            w["law"]["delta"].as_f64(),
            Some(if *case == "delta_0.01" { 0.01 } else { 0.05 })
        );
        assert_eq!(c["runs"][0]["counters"], c["runs"][1]["counters"], "{case}");
    }
    for e in p["engines"].as_array().unwrap() {
        let seconds: f64 = e["seconds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .sum();
        let all = e["seconds_all_cases"].as_f64().unwrap();
        assert!(
            (seconds - all).abs() <= 1e-12 * all.max(1.0),
            "{seconds} {all}"
        );
        let hours = e["core_hours"].as_f64().unwrap();
        assert!((hours - all * 1500.0 / 3600.0).abs() <= 1e-9 * hours.max(1.0));
    }
    // the table names the study and prints its core-hours
    let o = granular(
        tmp.path(),
        &[
            "bench",
            "--projection",
            "--config",
            "s.toml",
            "--engine",
            "fast",
            "--engine",
            "hybrid",
            "--t-max",
            "4",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    // the study names no engine: the default, hybrid, is marked as its own
    assert!(
        text.contains("projected study priced (s.toml), hybrid (the study's engine): "),
        "{text}"
    );
    assert!(
        text.contains(
            "## projection: study priced (s.toml), 2 cases x 1500 realizations, t = 0..4, N = 400"
        ),
        "{text}"
    );
    assert!(
        text.contains("projected study priced (s.toml), fast: "),
        "{text}"
    );
}

/// A study of the soft law is priced with the soft engine, its default there and the
/// only one that runs it (an event-driven engine named for it is refused; see the
/// bad-input corpus): one run per case, its contacts counted, the core-hours from its
/// seconds.
#[test]
fn bench_projection_prices_a_soft_study() {
    let tmp = tempfile::tempdir().unwrap();
    let study = r#"version = 1
name = "softly"
[system]
n = 200
[dynamics]
law = "soft"
chi = [0.2, 1.0]
delta = 0.02
[ensemble]
realizations = 30
seed = 5
blocks = 3
[observe]
times = { kind = "powers_of_two", t_max = 4 }
"#;
    std::fs::write(tmp.path().join("soft.toml"), study).unwrap();
    let o = granular(
        tmp.path(),
        &["bench", "--projection", "--config", "soft.toml", "--json"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p = &v["projection"];
    assert_eq!(p["realizations"], 30);
    let cases = p["comparisons"].as_array().unwrap();
    assert_eq!(cases.len(), 2);
    for c in cases {
        let runs = c["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 1);
        assert_eq!(runs[0]["engine"], "soft");
        assert_eq!(c["workload"]["law"]["law"], "soft", "{}", c["workload"]);
        assert!(runs[0]["counters"]["collisions"].as_u64().unwrap() > 0);
    }
    let e = &p["engines"][0];
    assert_eq!(e["engine"], "soft");
    let all = e["seconds_all_cases"].as_f64().unwrap();
    let hours = e["core_hours"].as_f64().unwrap();
    assert!(all > 0.0 && (hours - all * 30.0 / 3600.0).abs() <= 1e-9 * hours.max(1e-9));
}

/// The projection split into phases: per engine, every phase's collisions add up to
/// the run's, and the baseline's speed-up over itself is 1; with two repeats, each
/// speed-up lies between its two repeats' own (the median of two is their mean). A
/// phase the clock did not resolve says so and has no rates (never a null): the test
/// checks the structure either way, whatever the machine's speed.
#[test]
fn bench_projection_reports_phases() {
    let tmp = tempfile::tempdir().unwrap();
    let o = granular(
        tmp.path(),
        &[
            "bench",
            "--projection",
            "--t-max",
            "4",
            "--phase-at",
            "2",
            "--phase-at",
            "1",
            "--phase-at",
            "9",
            "--engine",
            "fast",
            "--engine",
            "ghost",
            "--repeats",
            "2",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(!text.contains("null") && !text.contains("NaN"), "{text}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let p = &v["projection"];
    // a resolved cost has a finite speed-up within its repeats'; an unresolved one none
    let within = |x: &serde_json::Value| {
        let repeats = x["speedup_by_repeat"].as_array().unwrap();
        if !x["resolved"].as_bool().unwrap() {
            assert!(x.get("speedup").is_none() && repeats.is_empty(), "{x}");
            return;
        }
        let s = x["speedup"].as_f64().unwrap();
        let r: Vec<f64> = repeats.iter().map(|r| r.as_f64().unwrap()).collect();
        assert_eq!(r.len(), 2);
        let (lo, hi) = (r[0].min(r[1]), r[0].max(r[1]));
        assert!(
            s.is_finite() && s > 0.0 && s >= lo * (1.0 - 1e-12) && s <= hi * (1.0 + 1e-12),
            "{s} {r:?}"
        );
    };
    // sorted, and the one after t_max left out
    assert_eq!(p["phases"], serde_json::json!([1.0, 2.0]));
    let comparisons = p["comparisons"].as_array().unwrap();
    let engines = p["engines"].as_array().unwrap();
    assert_eq!(engines.len(), 2);
    for (e, cost) in engines.iter().enumerate() {
        let phases = cost["phases"].as_array().unwrap();
        let bounds: Vec<(f64, f64)> = phases
            .iter()
            .map(|x| (x["from"].as_f64().unwrap(), x["to"].as_f64().unwrap()))
            .collect();
        assert_eq!(bounds, vec![(0.0, 1.0), (1.0, 2.0), (2.0, 4.0)]);
        within(cost);
        phases.iter().for_each(within);
        let in_phases: u64 = phases
            .iter()
            .map(|x| x["collisions"].as_u64().unwrap())
            .sum();
        let total: u64 = comparisons
            .iter()
            .map(|c| c["runs"][e]["counters"]["collisions"].as_u64().unwrap())
            .sum();
        assert_eq!(in_phases, total);
        for x in phases.iter().filter(|x| x["resolved"].as_bool().unwrap()) {
            let s = x["speedup"].as_f64().unwrap();
            assert!(x["ns_per_collision"].as_f64().unwrap() > 0.0);
            if e == 0 {
                assert!((s - 1.0).abs() < 1e-12, "{s}");
            }
        }
    }
}
