//! The ensemble pipeline: tables against an independent computation from the engine's
//! snapshots, the exact particle count identity, and bitwise invariance under thread
//! count, shard split and merge.

#![allow(clippy::unwrap_used)]

use granular_core::engine::{Engine, fast::FastEngine};
use granular_core::restitution::Step;
use granular_ensemble::config::Config;
use granular_ensemble::driver::{self, Launch};
use granular_ensemble::pool::Silent;
use granular_ensemble::rundir::Shard;
use granular_ensemble::study::{ProgramInfo, Study};
use granular_observe::table::Table;
use granular_observe::table_id::TableId;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::time::Duration;

fn program() -> ProgramInfo {
    ProgramInfo {
        name: "granular".into(),
        version: "test".into(),
        git_revision: "test".into(),
        build: "test".into(),
        toolchain: "test".into(),
    }
}

fn config(n: u64, realizations: u64, t_max: f64, boxes: u64) -> Config {
    let text = format!(
        r#"
version = 1
name = "t"
[system]
n = {n}
[dynamics]
law = "step"
r0 = 0.1
delta = [0.01, 0.05]
[ensemble]
realizations = {realizations}
seed = 77
blocks = 4
[observe]
times = {{ kind = "powers_of_two", t_max = {t_max} }}
dt = 1.0
boxes = {boxes}
bins_per_octave = 3
[correlations]
boxes = 256
lags = 8
bins_per_octave = 4
"#
    );
    Config::from_toml(&text, "test").unwrap()
}

fn run_into(study: &Study, dir: &Path, threads: usize, shard: Option<Shard>) {
    let cancel = AtomicBool::new(false);
    let launch = Launch {
        threads,
        shard,
        checkpoint: Duration::from_secs(3600),
        cancel: &cancel,
    };
    driver::run_new(study, dir, &launch, &Silent).unwrap();
}

fn read_table(dir: &Path, case: &str, id: TableId) -> Table {
    let text = std::fs::read_to_string(dir.join("tables").join(case).join(id.file_name())).unwrap();
    Table::from_csv(&text).unwrap()
}

/// `Σ_m m N(m,t) = N/B` in the `cluster_number` table of `case` at every time (boxes of
/// one particle spacing: the sum is 1).
fn assert_sizes_add_up(dir: &Path, case: &str, times: &[f64]) {
    let number = read_table(dir, case, TableId::ClusterNumber);
    for &t in times {
        let s: f64 = number
            .rows
            .iter()
            .filter(|r| r[0] == t)
            .map(|r| r[1] * r[2])
            .sum();
        assert!((s - 1.0).abs() < 1e-12, "Σ m N(m, {t}) = {s}");
    }
}

/// Every table file of a run, by relative path.
fn all_tables(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    for case in std::fs::read_dir(dir.join("tables")).unwrap() {
        let case = case.unwrap().path();
        let name = case.file_name().unwrap().to_string_lossy().to_string();
        add_files(&case, &name, &mut out);
    }
    out
}

/// The files under `dir` (and its folders), keyed `prefix/relative path`.
fn add_files(dir: &Path, prefix: &str, out: &mut BTreeMap<String, Vec<u8>>) {
    for f in std::fs::read_dir(dir).unwrap() {
        let f = f.unwrap().path();
        let key = format!("{prefix}/{}", f.file_name().unwrap().to_string_lossy());
        if f.is_dir() {
            add_files(&f, &key, out);
        } else {
            out.insert(key, std::fs::read(&f).unwrap());
        }
    }
}

/// (size, sigma, u_c, labels) of a cluster.
type NaiveCluster = (usize, f64, f64, Vec<usize>);

/// Clusters by the definition, independently of `granular-observe`: fill an occupancy
/// array of boxes, scan it from box 0, glue the runs that wrap around.
/// Returns (size, sigma, u_c, labels) per cluster in ring order from box 0.
fn naive_clusters(
    x: &[f64],
    u: &[f64],
    length: f64,
    boxes: usize,
) -> Vec<(usize, f64, f64, Vec<usize>)> {
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); boxes];
    for (i, &xi) in x.iter().enumerate() {
        let y = xi.rem_euclid(length);
        let b = ((y / (length / boxes as f64)) as usize).min(boxes - 1);
        members[b].push(i);
    }
    let mut stretches: Vec<Vec<usize>> = Vec::new(); // stretches of box indices
    let mut current: Vec<usize> = Vec::new();
    for (b, box_members) in members.iter().enumerate() {
        if box_members.is_empty() {
            if !current.is_empty() {
                stretches.push(std::mem::take(&mut current));
            }
        } else {
            current.push(b);
        }
    }
    if !current.is_empty() {
        if stretches.is_empty() {
            stretches.push(current); // no empty box at all
        } else if stretches[0][0] == 0 {
            let mut first = current;
            first.extend(stretches[0].iter().copied());
            stretches[0] = first; // wraps: the stretch ending at the last box joins the first
        } else {
            stretches.push(current);
        }
    }
    stretches
        .iter()
        .map(|stretch| {
            let labels: Vec<usize> = stretch
                .iter()
                .flat_map(|&b| members[b].iter().copied())
                .collect();
            let m = labels.len();
            let uc = labels.iter().map(|&i| u[i]).sum::<f64>() / m as f64;
            let s = labels.iter().map(|&i| (u[i] - uc).powi(2)).sum::<f64>() / m as f64;
            (m, s, uc, labels)
        })
        .collect()
}

#[test]
fn one_realization_tables_equal_a_direct_computation() {
    let n = 400u64;
    let boxes = 300u64; // fewer boxes than particles: clusters are larger
    let study = Study::new(&config(n, 1, 32.0, boxes), program()).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run_into(&study, &dir, 1, None);

    let case = &study.cases[0];
    let Some(delta) = case.law.delta() else {
        panic!("step law")
    };
    let ring = study.init.sample(study.seed(), 0).unwrap();
    let length = ring.length();
    let mut engine = FastEngine::new(ring, Step { r0: 0.1, delta });
    let sigma = read_table(&dir, &case.name, TableId::Sigma);
    let number = read_table(&dir, &case.name, TableId::ClusterNumber);
    let uc2 = read_table(&dir, &case.name, TableId::Uc2);
    let largest = read_table(&dir, &case.name, TableId::LargestSize);
    let largest_sigma = read_table(&dir, &case.name, TableId::LargestSigma);
    let frag = read_table(&dir, &case.name, TableId::Fragmentation);
    let energy = read_table(&dir, &case.name, TableId::Energy);
    // every interval [t', t' + 1] between base times 1, 2, 4, ..., 32 starts at a whole
    // time, so stepping through t = 1 ... 33 sees every observation time and every
    // interval; a row's starts are t0, t0 + 1, ... up to the next base time (16 at most)
    let row_of = |t: f64| -> Option<f64> {
        let t0 = 2f64.powi(t.log2().floor() as i32);
        (t < 32.0 && t - t0 < 16.0 || t == 32.0).then_some(t0)
    };
    let mut frag_by_row: BTreeMap<u64, BTreeMap<usize, (usize, usize)>> = BTreeMap::new();
    let mut previous: Option<Vec<NaiveCluster>> = None;
    for t in (1..=33).map(f64::from) {
        engine.advance(t).unwrap();
        let snap = engine.snapshot();
        let clusters = naive_clusters(&snap.x, &snap.u, length, boxes as usize);
        if study.schedule.times().contains(&t) {
            check_observation(
                t,
                &snap,
                &clusters,
                boxes,
                [&sigma, &number, &uc2, &largest, &largest_sigma, &energy],
            );
        }
        if let (Some(before), Some(t0)) = (&previous, row_of(t - 1.0)) {
            let rows = frag_by_row.entry(t0 as u64).or_default();
            for (m, fragmented) in fragmentations(before, &clusters, n as usize) {
                let e = rows.entry(m).or_default();
                e.0 += 1;
                e.1 += usize::from(fragmented);
            }
        }
        previous = Some(clusters);
    }
    assert_eq!(frag_by_row.len(), 6); // base times 1, 2, 4, 8, 16, 32
    for (&t0, by_m) in &frag_by_row {
        let t0 = t0 as f64;
        let frows: Vec<Vec<f64>> = frag.rows.iter().filter(|r| r[0] == t0).cloned().collect();
        assert_eq!(frows.len(), by_m.len(), "W_f rows at t = {t0}");
        let intervals = if t0 == 32.0 { 1.0 } else { t0.min(16.0) };
        for (row, (m, (c, f))) in frows.iter().zip(by_m) {
            assert_eq!((row[1], row[2]), (t0, t0 + intervals), "span of t = {t0}");
            assert_eq!(row[3], *m as f64);
            assert_eq!(row[6], *c as f64);
            assert!(
                (row[4] - *f as f64 / *c as f64).abs() < 1e-15,
                "W_f m = {m}, t = {t0}"
            );
        }
    }
}

/// The per-size tables, the largest cluster and the energy at observation time `t`
/// against the clusters counted directly.
fn check_observation(
    t: f64,
    snap: &granular_core::ring::Snapshot,
    clusters: &[NaiveCluster],
    boxes: u64,
    [sigma, number, uc2, largest, largest_sigma, energy]: [&Table; 6],
) {
    let mut by_m: BTreeMap<usize, (usize, f64, f64)> = BTreeMap::new();
    for (m, s, uc, _) in clusters {
        let e = by_m.entry(*m).or_default();
        e.0 += 1;
        e.1 += s;
        e.2 += uc * uc;
    }
    let rows = |table: &Table| -> Vec<Vec<f64>> {
        table.rows.iter().filter(|r| r[0] == t).cloned().collect()
    };
    let (srows, nrows, urows) = (rows(sigma), rows(number), rows(uc2));
    assert_eq!(srows.len(), by_m.len(), "sizes at t = {t}");
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * (1.0 + b.abs());
    for ((m, (count, s, u2)), ((sr, nr), ur)) in
        by_m.iter().zip(srows.iter().zip(&nrows).zip(&urows))
    {
        assert_eq!(sr[1], *m as f64);
        assert_eq!(sr[4], *count as f64);
        assert!(close(sr[2], s / *count as f64), "sigma m = {m}, t = {t}");
        assert!(close(ur[2], u2 / *count as f64), "uc2 m = {m}, t = {t}");
        assert!(
            close(nr[2], *count as f64 / boxes as f64),
            "N(m) m = {m}, t = {t}"
        );
    }
    // the largest cluster: first in ring order among the largest
    let big = clusters
        .iter()
        .fold(&clusters[0], |b, c| if c.0 > b.0 { c } else { b });
    assert_eq!(rows(largest)[0][1], big.0 as f64, "M_max at t = {t}");
    assert!((rows(largest_sigma)[0][1] - big.1).abs() <= 1e-12 * (1.0 + big.1));
    assert!((rows(energy)[0][1] - snap.energy()).abs() <= 1e-12);
}

/// For each cluster of `before`, its size and whether its successor in `after` (most
/// particles, then the larger, then the first in ring order) is smaller.
fn fragmentations(before: &[NaiveCluster], after: &[NaiveCluster], n: usize) -> Vec<(usize, bool)> {
    let mut owner = vec![0usize; n];
    for (k, c) in after.iter().enumerate() {
        for &i in &c.3 {
            owner[i] = k;
        }
    }
    before
        .iter()
        .map(|(m, _, _, labels)| {
            let mut count: BTreeMap<usize, usize> = BTreeMap::new();
            for &i in labels {
                *count.entry(owner[i]).or_default() += 1;
            }
            let best = count
                .iter()
                .max_by(|a, b| {
                    (a.1, after[*a.0].0, std::cmp::Reverse(a.0)).cmp(&(
                        b.1,
                        after[*b.0].0,
                        std::cmp::Reverse(b.0),
                    ))
                })
                .map(|(k, _)| *k)
                .unwrap();
            (*m, after[best].0 < *m)
        })
        .collect()
}

#[test]
fn cluster_sizes_add_up_to_the_particles_exactly() {
    let study = Study::new(&config(600, 6, 64.0, 600), program()).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run_into(&study, &dir, 2, None);
    let (rundir, _) = granular_ensemble::rundir::RunDir::open(&dir).unwrap();
    for case in &study.cases {
        let state = rundir.read_state(case).unwrap().unwrap();
        for i in 0..study.schedule.len() {
            let mut particles = 0u64;
            let mut realizations = 0u64;
            for b in &state.blocks {
                particles += b.times[i]
                    .by_size
                    .iter()
                    .map(|(m, s)| u64::from(*m) * s.clusters)
                    .sum::<u64>();
                realizations += b.times[i].realizations;
            }
            assert_eq!(particles, 600 * realizations, "time index {i}");
        }
        // and the table: Σ_m m N(m,t) = N/B
        assert_sizes_add_up(&dir, &case.name, study.schedule.times());
    }
}

#[test]
fn tables_do_not_depend_on_threads_or_shards() {
    let study = Study::new(&config(300, 7, 32.0, 300), program()).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let one = tmp.path().join("one");
    run_into(&study, &one, 1, None);
    let reference = all_tables(&one);
    assert!(reference.len() >= 30);
    for threads in [2, 3] {
        let dir = tmp.path().join(format!("threads{threads}"));
        run_into(&study, &dir, threads, None);
        assert!(
            all_tables(&dir) == reference,
            "tables differ with {threads} threads"
        );
    }
    let shards: Vec<_> = (0..3)
        .map(|i| {
            let d = tmp.path().join(format!("shard{i}"));
            run_into(&study, &d, 2, Some(Shard { index: i, count: 3 }));
            d
        })
        .collect();
    let merged = tmp.path().join("merged");
    driver::merge(
        &[shards[2].clone(), shards[0].clone(), shards[1].clone()],
        &merged,
        &program(),
    )
    .unwrap();
    assert!(
        all_tables(&merged) == reference,
        "merged shards differ from one run"
    );
    // an incomplete or duplicated set of shards is refused
    assert!(driver::merge(&shards[..2], &tmp.path().join("gap"), &program()).is_err());
    assert!(
        driver::merge(
            &[shards[0].clone(), shards[0].clone()],
            &tmp.path().join("dup"),
            &program()
        )
        .is_err()
    );
}

/// Several correlation grids: the nominal tables are those of a study of that grid
/// alone, each further grid's are those of a study with it as the only grid, and
/// shards merge to the same files (their states carry the further grids).
#[test]
fn further_correlation_grids_are_the_studies_of_each_grid() {
    let with = |boxes: &str| {
        let text = config(300, 6, 16.0, 300)
            .to_toml()
            .replace("boxes = 256", &format!("boxes = {boxes}"));
        Study::new(&Config::from_toml(&text, "grids").unwrap(), program()).unwrap()
    };
    let tmp = tempfile::tempdir().unwrap();
    let many = tmp.path().join("many");
    run_into(&with("[256, 128, 64]"), &many, 2, None);
    let files = all_tables(&many);
    for (boxes, prefix) in [
        (256, ""),
        (128, "correlations_B128/"),
        (64, "correlations_B64/"),
    ] {
        let alone = tmp.path().join(format!("alone{boxes}"));
        run_into(&with(&boxes.to_string()), &alone, 1, None);
        let reference = all_tables(&alone);
        let mut compared = 0;
        for (key, bytes) in &reference {
            let (case, file) = key.split_once('/').unwrap();
            let id = TableId::CORRELATIONS
                .iter()
                .find(|id| id.file_name() == file);
            if id.is_none() && !prefix.is_empty() {
                continue;
            }
            let ours = &files[&format!("{case}/{prefix}{file}")];
            assert!(ours == bytes, "{case}/{prefix}{file} differs");
            compared += 1;
        }
        assert!(compared >= 26, "{compared} tables compared for B = {boxes}");
    }
    let shards: Vec<_> = (0..2)
        .map(|i| {
            let d = tmp.path().join(format!("shard{i}"));
            run_into(
                &with("[256, 128, 64]"),
                &d,
                1,
                Some(Shard { index: i, count: 2 }),
            );
            d
        })
        .collect();
    let merged = tmp.path().join("merged");
    driver::merge(&shards, &merged, &program()).unwrap();
    assert!(
        all_tables(&merged) == files,
        "merged shards differ from one run"
    );
}

fn launch(cancel: &AtomicBool, shard: Option<Shard>) -> Launch<'_> {
    Launch {
        threads: 2,
        shard,
        checkpoint: Duration::from_secs(3600),
        cancel,
    }
}

fn message<T: std::fmt::Debug>(r: Result<T, driver::DriverError>) -> String {
    let e = r.expect_err("must fail");
    assert!(e.is_input_error(), "{e}");
    let m = e.to_string();
    assert!(!m.contains('\n'), "{m}");
    m
}

#[test]
fn merge_names_what_is_wrong_and_writes_nothing() {
    let study = Study::new(&config(200, 6, 8.0, 200), program()).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let p = |s: &str| tmp.path().join(s);
    let shards: Vec<_> = (0..3)
        .map(|i| {
            let d = p(&format!("s{i}"));
            run_into(&study, &d, 1, Some(Shard { index: i, count: 3 }));
            d
        })
        .collect();
    let out = p("out");
    // a missing shard: named by its index
    let m = message(driver::merge(
        &[shards[0].clone(), shards[2].clone()],
        &out,
        &program(),
    ));
    assert!(m.contains("shard 1/3 is missing"), "{m}");
    // the same directory twice
    let m = message(driver::merge(
        &[shards[0].clone(), shards[1].clone(), shards[0].clone()],
        &out,
        &program(),
    ));
    assert!(m.contains("is given twice"), "{m}");
    // overlapping shards of another split: both directories named
    let other = p("half");
    run_into(&study, &other, 1, Some(Shard { index: 0, count: 2 }));
    let m = message(driver::merge(
        &[shards[0].clone(), other.clone()],
        &out,
        &program(),
    ));
    assert!(
        m.contains("is in both") && m.contains("s0") && m.contains("half"),
        "{m}"
    );
    // a shard of another study: the differing key is named
    let mut c = config(200, 6, 8.0, 200);
    c.ensemble.seed = 78;
    let foreign = Study::new(&c, program()).unwrap();
    let f = p("foreign");
    run_into(&foreign, &f, 1, Some(Shard { index: 1, count: 3 }));
    let m = message(driver::merge(
        &[shards[0].clone(), f, shards[2].clone()],
        &out,
        &program(),
    ));
    assert!(
        m.contains("different studies") && m.contains("seed = 78"),
        "{m}"
    );
    // another program version
    let newer = ProgramInfo {
        version: "newer".into(),
        ..program()
    };
    let m = message(driver::merge(&shards, &out, &newer));
    assert!(
        m.contains("made by another program (granular test vs newer)"),
        "{m}"
    );
    assert!(!out.exists(), "a refused merge wrote {}", out.display());
    // another build of the same version: merged by it, or one of the shards made by it
    let rebuilt = ProgramInfo {
        build: "rebuilt".into(),
        ..program()
    };
    let m = message(driver::merge(&shards, &out, &rebuilt));
    assert_eq!(
        m,
        format!(
            "{} was made by another program (build test vs rebuilt): merge it with the binary that made it",
            shards[0].display()
        )
    );
    let other_build = Study::new(&study.config, rebuilt.clone()).unwrap();
    assert_ne!(other_build.fingerprint, study.fingerprint);
    let b = p("rebuilt");
    run_into(&other_build, &b, 1, Some(Shard { index: 1, count: 3 }));
    let m = message(driver::merge(
        &[shards[0].clone(), b.clone(), shards[2].clone()],
        &out,
        &program(),
    ));
    assert_eq!(
        m,
        format!(
            "{} and {} belong to different studies (build test vs rebuilt)",
            shards[0].display(),
            b.display()
        )
    );
    // another engine, same everything else
    let mut c = study.config.clone();
    c.dynamics.engine = Some(granular_core::engine::EngineKind::Reference);
    let other_engine = Study::new(&c, program()).unwrap();
    assert_ne!(other_engine.fingerprint, study.fingerprint);
    let e = p("engine");
    run_into(&other_engine, &e, 1, Some(Shard { index: 1, count: 3 }));
    let m = message(driver::merge(
        &[shards[0].clone(), e.clone(), shards[2].clone()],
        &out,
        &program(),
    ));
    assert_eq!(
        m,
        format!(
            "{} and {} belong to different studies (engine hybrid vs reference)",
            shards[0].display(),
            e.display()
        )
    );
    assert!(!out.exists(), "a refused merge wrote {}", out.display());
    // a resume by another build is refused and changes nothing
    let before = all_tables(&shards[1]);
    let manifest = std::fs::read(shards[1].join("manifest.json")).unwrap();
    let go = AtomicBool::new(false);
    let m = message(driver::resume(
        &shards[1],
        &rebuilt,
        &launch(&go, None),
        &Silent,
    ));
    assert_eq!(
        m,
        format!(
            "{} was made by another program (build test vs rebuilt): resume it with the binary that made it",
            shards[1].display()
        )
    );
    assert!(all_tables(&shards[1]) == before);
    assert_eq!(
        std::fs::read(shards[1].join("manifest.json")).unwrap(),
        manifest
    );
    // an interrupted shard is named, with how to finish it
    let (rd, _) = granular_ensemble::rundir::RunDir::open(&shards[1]).unwrap();
    let mut state = rd.read_state(&study.cases[0]).unwrap().unwrap();
    state.done = granular_observe::state::RealizationSet::default();
    std::fs::write(
        shards[1]
            .join("state")
            .join(format!("{}.acc", study.cases[0].name)),
        state.encode(),
    )
    .unwrap();
    let m = message(driver::merge(&shards, &out, &program()));
    assert!(
        m.contains("s1 is incomplete") && m.contains("--resume"),
        "{m}"
    );
    assert!(!out.exists());
}

#[test]
fn cancelled_run_resumes_to_the_same_tables() {
    let study = Study::new(&config(300, 8, 32.0, 300), program()).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    run_into(&study, &whole, 2, None);
    // cancelled before it starts: nothing done, resumable
    let dir = tmp.path().join("cut");
    let cancel = AtomicBool::new(true);
    let s = driver::run_new(&study, &dir, &launch(&cancel, None), &Silent).unwrap();
    assert_eq!(s.status, granular_ensemble::rundir::Status::Interrupted);
    let (_, m) = granular_ensemble::rundir::RunDir::open(&dir).unwrap();
    assert_eq!(m.status, granular_ensemble::rundir::Status::Interrupted);
    let go = AtomicBool::new(false);
    let s = driver::resume(&dir, &program(), &launch(&go, None), &Silent).unwrap();
    assert_eq!(s.status, granular_ensemble::rundir::Status::Complete);
    assert!(all_tables(&dir) == all_tables(&whole));
    // resuming a complete run does nothing and changes no table
    let s = driver::resume(&dir, &program(), &launch(&go, None), &Silent).unwrap();
    assert_eq!(s.totals.realizations, 0);
    assert!(all_tables(&dir) == all_tables(&whole));
}

#[test]
fn start_or_continue_checks_study_and_shard() {
    let study = Study::new(&config(200, 4, 8.0, 200), program()).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s0");
    let go = AtomicBool::new(false);
    let shard = Some(Shard { index: 0, count: 2 });
    let s = driver::run_or_resume(&study, &dir, &launch(&go, shard), &Silent).unwrap();
    assert_eq!(s.totals.realizations, 2 * study.cases.len() as u64);
    // again: continues (nothing left to do)
    let s = driver::run_or_resume(&study, &dir, &launch(&go, shard), &Silent).unwrap();
    assert_eq!(s.totals.realizations, 0);
    let (_, m) = granular_ensemble::rundir::RunDir::open(&dir).unwrap();
    let kinds: Vec<_> = m.sessions.iter().map(|s| s.kind.as_str()).collect();
    assert_eq!(kinds, ["run", "resume"]);
    // another shard or another study in the same directory: refused
    let m = message(driver::run_or_resume(
        &study,
        &dir,
        &launch(&go, Some(Shard { index: 1, count: 2 })),
        &Silent,
    ));
    assert!(m.contains("holds shard 0/2, not shard 1/2"), "{m}");
    let mut c = config(200, 4, 8.0, 200);
    c.ensemble.seed = 1;
    let other = Study::new(&c, program()).unwrap();
    let m = message(driver::run_or_resume(
        &other,
        &dir,
        &launch(&go, shard),
        &Silent,
    ));
    assert!(
        m.contains("holds another study (configurations differ: `seed = 77` vs `seed = 1`)"),
        "{m}"
    );
    // the same configuration with another engine, or built by another build
    let mut c = study.config.clone();
    c.dynamics.engine = Some(granular_core::engine::EngineKind::Ghost);
    let other = Study::new(&c, program()).unwrap();
    let m = message(driver::run_or_resume(
        &other,
        &dir,
        &launch(&go, shard),
        &Silent,
    ));
    assert!(
        m.ends_with("holds another study (engine hybrid vs ghost): choose another --out"),
        "{m}"
    );
    let rebuilt = ProgramInfo {
        build: "rebuilt".into(),
        ..program()
    };
    let other = Study::new(&study.config, rebuilt).unwrap();
    let m = message(driver::run_or_resume(
        &other,
        &dir,
        &launch(&go, shard),
        &Silent,
    ));
    assert!(
        m.ends_with(
            "was made by another program (build test vs rebuilt): resume it with the binary that made it, or choose another --out"
        ),
        "{m}"
    );
}

#[test]
fn a_run_directory_is_locked_while_in_use() {
    let study = Study::new(&config(200, 2, 4.0, 200), program()).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run_into(&study, &dir, 1, None);
    let held = granular_ensemble::rundir::RunDir::open_for_update(&dir).unwrap();
    let go = AtomicBool::new(false);
    let m = message(driver::resume(
        &dir,
        &program(),
        &launch(&go, None),
        &Silent,
    ));
    assert!(m.contains("in use by another granular process"), "{m}");
    drop(held);
    driver::resume(&dir, &program(), &launch(&go, None), &Silent).unwrap();
}

#[test]
fn resume_refuses_states_outside_the_share() {
    let study = Study::new(&config(200, 4, 4.0, 200), program()).unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    run_into(&study, &a, 1, Some(Shard { index: 0, count: 2 }));
    run_into(&study, &b, 1, Some(Shard { index: 1, count: 2 }));
    // shard 1's state copied into shard 0
    let name = format!("{}.acc", study.cases[0].name);
    std::fs::copy(b.join("state").join(&name), a.join("state").join(&name)).unwrap();
    let go = AtomicBool::new(false);
    let m = message(driver::resume(&a, &program(), &launch(&go, None), &Silent));
    assert!(m.contains("outside this run's share 0..2"), "{m}");
}

/// The ghost engine from `t = 0` in the pipeline (the hybrid engine runs it only after
/// its hand-off, which a study this small and short never reaches): the exact particle
/// count identity, bitwise invariance under the thread count, and the fast engine's
/// tables within their statistical errors (the two engines round differently, so
/// trajectories part).
#[test]
fn ghost_engine_study_agrees_with_the_fast_engine() {
    let fast = config(600, 8, 64.0, 600);
    let mut ghost = fast.clone();
    ghost.dynamics.engine = Some(granular_core::engine::EngineKind::Ghost);
    let (fast, ghost) = (
        Study::new(&fast, program()).unwrap(),
        Study::new(&ghost, program()).unwrap(),
    );
    let tmp = tempfile::tempdir().unwrap();
    let (a, b, c) = (
        tmp.path().join("fast"),
        tmp.path().join("ghost1"),
        tmp.path().join("ghost2"),
    );
    run_into(&fast, &a, 2, None);
    run_into(&ghost, &b, 1, None);
    run_into(&ghost, &c, 2, None);
    assert!(
        all_tables(&b) == all_tables(&c),
        "ghost engine: tables depend on threads"
    );
    for case in &ghost.cases {
        assert_sizes_add_up(&b, &case.name, ghost.schedule.times());
        for name in [
            TableId::Energy,
            TableId::CollisionsTotal,
            TableId::LargestSize,
        ] {
            let (x, y) = (
                read_table(&a, &case.name, name),
                read_table(&b, &case.name, name),
            );
            assert_eq!(x.rows.len(), y.rows.len());
            for (p, q) in x.rows.iter().zip(&y.rows) {
                assert_eq!(p[0], q[0]);
                let err = (p[2] * p[2] + q[2] * q[2]).sqrt();
                assert!(
                    (p[1] - q[1]).abs() <= 4.0 * err + 1e-9 * p[1].abs(),
                    "{name} at t = {}: fast {} ± {}, ghost {} ± {}",
                    p[0],
                    p[1],
                    p[2],
                    q[1],
                    q[2]
                );
            }
        }
    }
}
