//! Interruption and resume, with the real binary: SIGTERM and SIGINT stop a run after
//! a final checkpoint (exit code 3, status `interrupted`); SIGKILL at seeded random
//! moments, then resume, again and again until complete. In every case the tables end
//! bitwise identical to an uninterrupted run. SIGINT stops a validation too (exit code
//! 3, no report).

#![allow(clippy::unwrap_used)]

mod util;

use granular_observe::state::CaseState;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::sync::Mutex;
use std::time::{Duration, Instant};
use util::{GRANULAR, Rng, assert_same_tables, granular, manifest, stderr};

/// The tests here run studies that use both cores: one at a time.
static SERIAL: Mutex<()> = Mutex::new(());

/// How long a step may take before the test calls it a hang: generous, so that a
/// machine loaded by other jobs never fails a test by being slow.
const HANG: Duration = Duration::from_secs(600);

const CASES: [&str; 2] = ["delta_0.01", "delta_0.05"];
const REALIZATIONS: u64 = 40;

fn spawn(dir: &Path, args: &[&str]) -> Child {
    Command::new(GRANULAR)
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The uninterrupted reference run; returns how long it took.
fn reference(tmp: &Path) -> Duration {
    std::fs::write(
        tmp.join("study.toml"),
        util::study("cut", 2000, REALIZATIONS, 64),
    )
    .unwrap();
    let t = Instant::now();
    let o = granular(
        tmp,
        &["run", "study.toml", "--out", "whole", "--threads", "2"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    t.elapsed()
}

/// Realizations done per case, read from the state files (which must decode: no
/// checkpoint may leave a torn or mixed file behind), or `None` if the run directory
/// does not exist (yet). A run directory that exists is always whole.
fn done(dir: &Path) -> Option<Vec<u64>> {
    if !dir.exists() {
        return None;
    }
    let m = manifest(dir);
    assert_eq!(m["format"], "granular-run");
    Some(
        CASES
            .iter()
            .map(|c| {
                let bytes = std::fs::read(dir.join("state").join(format!("{c}.acc"))).unwrap();
                let state = CaseState::decode(&bytes)
                    .unwrap_or_else(|e| panic!("{}: state {c}: {e}", dir.display()));
                assert!(
                    state
                        .done
                        .ranges()
                        .iter()
                        .all(|&(_, hi)| hi <= REALIZATIONS)
                );
                state.done.len()
            })
            .collect(),
    )
}

fn wait_for(child: &mut Child, limit: Duration) -> Option<std::process::ExitStatus> {
    let start = Instant::now();
    loop {
        if let Some(s) = child.try_wait().unwrap() {
            return Some(s);
        }
        if start.elapsed() >= limit {
            return None;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

#[test]
fn sigterm_and_sigint_save_the_state_and_exit_3_then_resume() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let tmp = tmp.path();
    reference(tmp);
    for signal in ["TERM", "INT"] {
        let dir = tmp.join(format!("sig{signal}"));
        let mut child = spawn(
            tmp,
            &[
                "run",
                "study.toml",
                "--out",
                dir.to_str().unwrap(),
                "--threads",
                "2",
                "--checkpoint-seconds",
                "0.1",
            ],
        );
        // the handler is in place once the run directory exists; signal once a
        // checkpoint has saved some realizations: by progress, not by time, so the
        // signal lands mid-run however fast the machine is
        let start = Instant::now();
        while !dir.join("manifest.json").exists() || done(&dir).unwrap().iter().sum::<u64>() == 0 {
            assert!(start.elapsed() < HANG, "run did not start");
            std::thread::sleep(Duration::from_millis(2));
        }
        let k = Command::new("kill")
            .args(["-s", signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(k.success());
        let status = wait_for(&mut child, HANG).expect("stops after a signal");
        let mut err = String::new();
        std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
        assert_eq!(status.code(), Some(3), "SIG{signal}: {err}");
        let last = err.lines().last().unwrap_or("");
        assert!(
            last.starts_with("granular: interrupted: ")
                && last.ends_with(&format!("granular run --resume {}", dir.display())),
            "SIG{signal}: {last}"
        );
        let m = manifest(&dir);
        assert_eq!(m["status"], "interrupted", "SIG{signal}");
        let counts = done(&dir).unwrap();
        assert!(
            counts.iter().any(|&d| d < REALIZATIONS),
            "SIG{signal} came too late to interrupt anything: {counts:?}"
        );
        // the manifest agrees with the states it was written after
        for (i, d) in counts.iter().enumerate() {
            assert_eq!(m["cases"][i]["realizations_done"], *d);
        }
        let o = granular(tmp, &["run", "--resume", dir.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert_eq!(manifest(&dir)["status"], "complete");
        assert_eq!(done(&dir).unwrap(), [REALIZATIONS; 2]);
        assert_same_tables(&tmp.join("whole"), &dir);
    }
}

#[test]
fn sigkill_at_random_moments_then_resume_gives_the_same_tables() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let tmp = tmp.path();
    let full = reference(tmp);
    let dir = tmp.join("killed");
    let d = dir.to_str().unwrap().to_string();
    let mut rng = Rng::new(20_260_101);
    let (mut kills, mut attempts) = (0, 0);
    let mut before: Vec<u64> = vec![0, 0];
    // the kill moments are drawn within `scale`, the reference run's duration at first;
    // a run that completes before enough kills have landed (the machine got faster than
    // during the reference run) is checked, and the experiment starts over with half
    // the scale: the test adapts to the machine's speed instead of depending on it
    let mut scale = full;
    loop {
        attempts += 1;
        assert!(attempts <= 80, "no completion after {attempts} attempts");
        // alternate the two ways of continuing: start-or-continue with the config,
        // and a plain --resume of the directory once it exists
        let args: Vec<&str> = if attempts % 2 == 0 && dir.exists() {
            vec!["run", "--resume", &d]
        } else {
            vec!["run", "study.toml", "--out", &d, "--resume"]
        };
        let mut args = args;
        args.extend(["--threads", "2", "--checkpoint-seconds", "0.02"]);
        let mut child = spawn(tmp, &args);
        if kills < 8 {
            // a moment within the time the remaining work would take, so that kills
            // land early (before the directory exists), mid-run and mid-checkpoint
            let left = 1.0 - before.iter().sum::<u64>() as f64 / (2 * REALIZATIONS) as f64;
            let at = Duration::from_millis(5) + scale.mul_f64(0.7 * left * rng.next_f64());
            if wait_for(&mut child, at).is_none() {
                child.kill().unwrap(); // SIGKILL
                child.wait().unwrap();
                kills += 1;
                // no realization once saved is lost, none is counted twice
                let now = done(&dir).unwrap_or_else(|| vec![0, 0]);
                for (b, n) in before.iter().zip(&now) {
                    assert!(n >= b && *n <= REALIZATIONS, "{before:?} -> {now:?}");
                }
                before = now;
                continue;
            }
        }
        let status = wait_for(&mut child, HANG).expect("finishes");
        let mut err = String::new();
        std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
        assert!(status.success(), "attempt {attempts}: {err}");
        if kills >= 6 {
            break;
        }
        assert_same_tables(&tmp.join("whole"), &dir);
        std::fs::remove_dir_all(&dir).unwrap();
        before = vec![0, 0];
        scale /= 2;
    }
    assert!(kills >= 6, "only {kills} kills landed before completion");
    assert_eq!(manifest(&dir)["status"], "complete");
    assert_eq!(done(&dir).unwrap(), [REALIZATIONS; 2]);
    assert_same_tables(&tmp.join("whole"), &dir);
    // the killed writers' temporaries were cleaned up by the resumes
    let stray: Vec<_> = std::fs::read_dir(dir.join("state"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .filter(|n| n.to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
    eprintln!("{kills} SIGKILLs in {attempts} attempts; reference run {full:?}");
}

#[test]
fn sigint_stops_validate_with_exit_3_and_no_report() {
    let _serial = SERIAL.lock().unwrap_or_else(|e| e.into_inner());
    let tmp = tempfile::tempdir().unwrap();
    let tmp = tmp.path();
    let out = tmp.join("v");
    let mut child = spawn(tmp, &["validate", "--fast", "--out", out.to_str().unwrap()]);
    // the handler is in place once the first study's run directory exists
    let start = Instant::now();
    while !std::fs::read_dir(&out)
        .is_ok_and(|mut d| d.any(|e| e.is_ok_and(|e| e.path().join("manifest.json").exists())))
    {
        assert!(start.elapsed() < HANG, "validation did not start");
        std::thread::sleep(Duration::from_millis(5));
    }
    let k = Command::new("kill")
        .args(["-s", "INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(k.success());
    let Some(status) = wait_for(&mut child, HANG) else {
        let _ = child.kill();
        panic!("validate did not stop after SIGINT");
    };
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert_eq!(status.code(), Some(3), "{err}");
    let last = err.lines().last().unwrap_or("");
    assert!(
        last.starts_with("granular: validation interrupted in '")
            && last.contains("': no report written; its runs so far are in ")
            && last.ends_with("; run it again with a new --out"),
        "{last}"
    );
    assert!(!out.join("validation.md").exists());
    assert!(!out.join("validation.json").exists());
    // the study under way saved what it finished and says it was interrupted
    let statuses: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .filter(|e| e.path().join("manifest.json").exists())
        .map(|e| manifest(&e.path())["status"].as_str().unwrap().to_string())
        .collect();
    assert!(statuses.iter().any(|s| s == "interrupted"), "{statuses:?}");
}
