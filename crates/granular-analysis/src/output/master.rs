//! The report's section on the master equation: the paper's eq. 3 integrated from the
//! measured `N(m, t0)` with the measured rates, two octaves on, for every case and
//! start time ([`crate::estimate::fragmentation::master`]).

use std::fmt::Write;

use super::AnalysisOutput;
use crate::data::text::short;
use crate::estimate::fragmentation::master::{Closure, ClosurePoint, MasterEquation, Measured};
use crate::estimate::{EstimateId, Key};

/// How far past `t0` the tables read the closure, as a factor.
const READ_AT: f64 = 4.0;

fn measured(m: &Measured) -> String {
    match m.se {
        Some(se) => format!("{} ± {}", short(m.value), short(se)),
        None => short(m.value),
    }
}

/// The closure two octaves after `t0`, if the integration got there.
fn at_read(c: &Closure) -> Option<&ClosurePoint> {
    c.at(READ_AT * c.t0)
}

/// The section's markdown, empty without transition tables.
#[must_use]
pub fn section(out: &AnalysisOutput) -> String {
    let Some(me) = &out.master_equation else {
        return String::new();
    };
    let mut cases: Vec<&str> = Vec::new();
    let mut starts: Vec<f64> = Vec::new();
    for c in &me.closures {
        if !cases.contains(&c.case.as_str()) {
            cases.push(&c.case);
        }
        if !starts.iter().any(|t| crate::data::same(*t, c.t0)) {
            starts.push(c.t0);
        }
    }
    starts.sort_by(f64::total_cmp);
    let mut s = String::new();
    s.push_str("## Does the master equation close?\n\n");
    let _ = write!(
        s,
        "The paper's eq. 3 integrated from the measured N(m, t0) with the measured rates W(m -> m'; t) (forward Euler in steps of dt = {}, each row's rates until the next base time) and compared with the measured N(m, t) {READ_AT} t0 later. Every cluster moves to its successor's size, so the equation as written keeps the number of clusters: a merger is counted once per predecessor, and the smaller piece of a fragmentation, nobody's successor, is never born. *Particles*: the mass m N(m) carried by the same rates, which counts a merger right and conserves the particles; D_M is the fraction of particles the equation puts in clusters of the wrong size, per size and over logarithmic bins of sizes (four per octave: a particle a size off is not counted). *Fragments born*: the same, except that a fragmentation m -> m' < m puts the other m - m' particles in a new cluster (a binary split), so that every particle is counted once and both a merger and a binary split land where they should. *Clusters*: D_N = Σ|N_int - N_meas| / Σ N_meas, and R = Σ N_int / Σ N_meas shows the counting alone. In brackets the noise scale: what independent errors of the measured N(m, t) would give (the integration shares the realizations, so a closed equation can read below it; one far above it does not close). Errors: jackknife over {} blocks, each replica integrated from its own N(m, t0) with its own rates.\n\n",
        short(me.dt),
        me.replicas
    );
    s.push_str(&crossover_line(out, &cases));
    if let Some(t) = me.partial_rates_from {
        let _ = write!(
            s,
            "**From t = {} on, each rate row averages fewer intervals than the gap to the next observation time** (`observe.rates.max_intervals`): its rates stand for a longer span than they were measured over, and the closure from there on measures that sampling too (a study with `max_intervals = 0` counts every interval).\n\n",
            short(t)
        );
    }
    table(
        &mut s,
        me,
        &cases,
        &starts,
        "D_M with the fragments born, over bins of sizes (noise)",
        |p| {
            format!(
                "{} ({})",
                measured(&p.born_binned),
                short(p.mass_binned_noise)
            )
        },
    );
    table(
        &mut s,
        me,
        &cases,
        &starts,
        "D_M over bins of sizes (noise)",
        |p| {
            format!(
                "{} ({})",
                measured(&p.mass_binned),
                short(p.mass_binned_noise)
            )
        },
    );
    table(&mut s, me, &cases, &starts, "D_M per size (noise)", |p| {
        format!("{} ({})", measured(&p.mass), short(p.mass_noise))
    });
    table(&mut s, me, &cases, &starts, "D_N (noise); R", |p| {
        format!(
            "{} ({}); {}",
            measured(&p.number),
            short(p.number_noise),
            measured(&p.count_ratio)
        )
    });
    s
}

/// `t1` of every case that has one, to read the start times against.
fn crossover_line(out: &AnalysisOutput, cases: &[&str]) -> String {
    let t1: Vec<String> = cases
        .iter()
        .filter_map(|c| {
            let v = out.row(Key::of_case(EstimateId::T1, c))?.value?;
            Some(format!("{c}: {}", short(v)))
        })
        .collect();
    if t1.is_empty() {
        return String::new();
    }
    format!("Start times before and after t1 ({}).\n\n", t1.join(", "))
}

fn table(
    s: &mut String,
    me: &MasterEquation,
    cases: &[&str],
    starts: &[f64],
    what: &str,
    cell: impl Fn(&ClosurePoint) -> String,
) {
    let _ = writeln!(s, "| t0 | {} |", cases.join(" | "));
    let _ = writeln!(s, "|{}", " --- |".repeat(cases.len() + 1));
    for &t0 in starts {
        let cells: Vec<String> = cases
            .iter()
            .map(|c| {
                me.closure(c, t0)
                    .and_then(at_read)
                    .map_or("—".to_string(), &cell)
            })
            .collect();
        let _ = writeln!(s, "| {} | {} |", short(t0), cells.join(" | "));
    }
    let _ = writeln!(s, "\n{what} at {READ_AT} t0.\n");
}
