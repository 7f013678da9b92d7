//! `granular analyze`, `granular figures`, `granular reproduce`.

use crate::cli::{AnalyzeArgs, FiguresArgs, ReproduceArgs, RunArgs};
use crate::failure::input;
use granular_analysis::data::{Law as CaseLaw, StudyData, case_from_tables};
use granular_analysis::output::AnalysisOutput;
use granular_analysis::{AnalysisError, Replicas};
use granular_ensemble::rundir::RunDir;
use granular_ensemble::study::Study;
use granular_observe::state::CaseState;
use granular_observe::tables::replica_tables;
use std::path::Path;

/// A run directory's study and states, for jackknife replicas.
struct Blocks {
    study: Study,
    states: Vec<CaseState>,
    live: Vec<usize>,
}

fn blocks(dir: &Path) -> anyhow::Result<Blocks> {
    let (rundir, manifest) = RunDir::open(dir).map_err(|e| input(e.to_string()))?;
    let study = Study::new(&manifest.config, manifest.program.clone())
        .map_err(|e| input(format!("{}: {}", dir.display(), e.0)))?;
    let mut states = Vec::new();
    for case in &study.cases {
        let state = rundir
            .read_state(case)
            .map_err(|e| input(e.to_string()))?
            .ok_or_else(|| {
                input(format!(
                    "{}: no accumulator state for case {}",
                    dir.display(),
                    case.name
                ))
            })?;
        states.push(state);
    }
    let g = study.blocks;
    let live = (0..g)
        .filter(|&b| {
            states
                .iter()
                .all(|s| s.blocks.get(b).is_some_and(|t| t.realizations > 0))
        })
        .collect();
    Ok(Blocks {
        study,
        states,
        live,
    })
}

impl Blocks {
    fn replica(&self, k: usize) -> Result<StudyData, AnalysisError> {
        let g = self.live[k];
        let ctx = self.study.table_context();
        let mut cases = Vec::new();
        for (case, state) in self.study.cases.iter().zip(&self.states) {
            let tables = replica_tables(&ctx, &state.blocks, g).into_iter().collect();
            let law = serde_json::to_value(case.law)
                .ok()
                .and_then(|v| CaseLaw::from_json(&v))
                .unwrap_or_else(|| CaseLaw::from_case_name(&case.name));
            cases.push(case_from_tables(&case.name, law, &tables)?);
        }
        Ok(StudyData {
            cases,
            dt: Some(self.study.schedule.dt()),
        })
    }
}

fn analysis_error(e: AnalysisError) -> anyhow::Error {
    match e {
        AnalysisError::Io { .. } | AnalysisError::Figure { .. } => anyhow::Error::new(e),
        other => input(other.to_string()),
    }
}

/// Analyses `dir` with jackknife replicas from its blocks and prints the exponents.
pub fn analyze(dir: &Path) -> anyhow::Result<AnalysisOutput> {
    let b = blocks(dir)?;
    let make = |k: usize| b.replica(k);
    let replicas = (b.live.len() >= 2).then_some(Replicas::Generated {
        count: b.live.len(),
        make: &make,
    });
    eprintln!(
        "granular: analysing {} ({} case(s), {} jackknife replicas)",
        dir.display(),
        b.study.cases.len(),
        if replicas.is_some() { b.live.len() } else { 0 }
    );
    let out = granular_analysis::analyze_run(dir, replicas).map_err(analysis_error)?;
    print_rows(&out);
    println!(
        "wrote {} and {}",
        dir.join("analysis.json").display(),
        dir.join("report.md").display()
    );
    Ok(out)
}

fn fmt(v: Option<f64>) -> String {
    v.map_or_else(|| "-".into(), |x| format!("{x:.4}"))
}

fn print_rows(out: &AnalysisOutput) {
    println!(
        "{:<26} {:>10} {:>10} {:>10}  {:<17} range / reason",
        "quantity", "estimate", "error", "paper", "status"
    );
    for r in &out.rows {
        let what = match (&r.reason, r.status) {
            (Some(reason), s) if s != granular_analysis::estimate::Status::Ok => reason.clone(),
            _ => r.fit_range.clone(),
        };
        let what: String = what.chars().take(90).collect();
        println!(
            "{:<26} {:>10} {:>10} {:>10}  {:<17} {}",
            r.symbol,
            fmt(r.value),
            fmt(r.uncertainty),
            fmt(r.paper_value),
            r.status.label(),
            what
        );
    }
}

pub fn run_analyze(a: AnalyzeArgs) -> anyhow::Result<()> {
    analyze(&a.dir).map(|_| ())
}

/// Draws the figures of `dir`.
pub fn figures(dir: &Path) -> anyhow::Result<()> {
    if !RunDir::is_run(dir) {
        return Err(input(format!(
            "{} is not a run directory (no readable manifest.json)",
            dir.display()
        )));
    }
    let files = granular_analysis::draw_figures(dir).map_err(analysis_error)?;
    println!(
        "wrote {} figure files to {}",
        files.len(),
        dir.join("figures").display()
    );
    Ok(())
}

pub fn run_figures(a: FiguresArgs) -> anyhow::Result<()> {
    figures(&a.dir)
}

pub fn run_reproduce(a: ReproduceArgs) -> anyhow::Result<()> {
    let summary = crate::commands::run::execute(RunArgs {
        config: a.config,
        preset: a.preset,
        out: a.out,
        threads: a.threads,
        shard: None,
        resume: None,
        checkpoint_seconds: 5.0,
    })?;
    if summary.status != granular_ensemble::rundir::Status::Complete {
        return Err(input(format!(
            "the run did not complete; resume it with granular run --resume {}, then run granular analyze and granular figures",
            summary.dir.display()
        )));
    }
    analyze(&summary.dir)?;
    figures(&summary.dir)?;
    println!("report: {}", summary.dir.join("report.md").display());
    Ok(())
}
