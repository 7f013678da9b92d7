//! `report.md`: first the paper's claims with their tests and verdicts, then the
//! exponent table, crossovers, consistency checks, which coarse-graining choice moves
//! what, the components of every estimate, the methods and the figures. One function
//! per section.

use super::{AnalysisOutput, ClaimRow, CoarseVariant, MoveCell, Row, pm};
use crate::data::text::short;
use crate::estimate::jackknife::UncertaintyMethod;
use crate::estimate::{EstimateId, Kind, Part, Status, claims};

fn md_escape(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The headline exponents of the report's summary table, in the paper's order.
const SUMMARY: &[EstimateId] = &[
    EstimateId::X1,
    EstimateId::X1_SLOPE,
    EstimateId::X2_OVER_X1,
    EstimateId::X2,
    EstimateId::UC2_SLOPE,
    EstimateId::SIGMA_MAX_SLOPE,
    EstimateId::M_MAX_SLOPE,
    EstimateId::ENERGY_SLOPE,
    EstimateId::T1_DELTA_EXPONENT,
    EstimateId::ETA,
    EstimateId::LARGE_M_AMPLITUDE,
    EstimateId::LARGE_M_EXPONENT,
    EstimateId::ALPHA,
    EstimateId::TAU,
    EstimateId::BETA,
    EstimateId::SMALL_M_EXPONENT,
    EstimateId::DELTA_SIZE_EXPONENT,
];

/// Whether the number is a result by the rules under *Methods* (never whether it
/// agrees with the paper: that is the verdict column).
fn status_word(r: &Row) -> String {
    match r.status {
        Status::Ok => "determined".into(),
        Status::Unreliable => "unreliable".into(),
        Status::InsufficientData => "insufficient data".into(),
    }
}

/// The verdict against the paper with its qualifiers, or why there is none.
fn verdict_word(r: &Row) -> String {
    r.verdict.as_ref().map_or_else(
        || "no paper value".into(),
        |v| claims::verdict_text(v, &r.qualifiers),
    )
}

fn error_source(r: &Row) -> String {
    match r.uncertainty_method {
        UncertaintyMethod::Jackknife => match r.birge {
            Some(b) => format!(
                "jackknife, {} blocks, × {b:.2} (Birge: the parts scatter beyond their errors)",
                r.replicas_used
            ),
            None => format!("jackknife, {} blocks", r.replicas_used),
        },
        UncertaintyMethod::FitBased => "fit".to_string(),
        UncertaintyMethod::None => "—".to_string(),
    }
}

/// A report being written, line by line.
struct Md(String);

impl Md {
    fn line(&mut self, l: &str) {
        self.0.push_str(l);
        self.0.push('\n');
    }

    fn para(&mut self, l: &str) {
        self.line(l);
        self.line("");
    }

    fn table(&mut self, head: &[&str]) {
        self.line(&format!("| {} |", head.join(" | ")));
        self.line(&format!("|{}", " --- |".repeat(head.len())));
    }

    fn row(&mut self, cells: &[String]) {
        self.line(&format!("| {} |", cells.join(" | ")));
    }
}

/// The text of `report.md`.
#[must_use]
pub fn report_markdown(out: &AnalysisOutput) -> String {
    let mut md = Md(String::new());
    header(&mut md, out);
    claims(&mut md, out);
    exponents(&mut md, out);
    crossovers(&mut md, out);
    md.0.push_str(&super::definitions::section(out));
    checks(&mut md, out);
    md.0.push_str(&super::control::section(out));
    md.0.push_str(&super::master::section(out));
    md.0.push_str(&super::across::section(out));
    moves(&mut md, out);
    details(&mut md, out);
    methods(&mut md, out);
    figures(&mut md, out);
    md.0
}

fn header(md: &mut Md, out: &AnalysisOutput) {
    md.para("# Analysis report");
    md.para(&format!(
        "Run directory `{}`, analysed by granular-analysis {}. Reduced units throughout: lengths in the initial mean spacing, velocities in the width of the initial Gaussian, times in spacing / velocity width (the initial mean collision time is sqrt(pi)/2 = 0.886 of these).",
        out.run_dir, out.program_version
    ));
    for w in &out.warnings {
        md.para(&format!("**Warning**: {}.", md_escape(w)));
    }
    md.para("## Cases");
    md.table(&["case", "law", "realizations", "times", "t range", "tables"]);
    for c in &out.cases {
        md.row(&[
            c.name.clone(),
            format!("`{}`", serde_json::to_string(&c.law).unwrap_or_default()),
            c.realizations.map_or("—".into(), short),
            c.times.to_string(),
            format!(
                "{} – {}",
                c.t_min.map_or("—".into(), short),
                c.t_max.map_or("—".into(), short)
            ),
            c.tables.len().to_string(),
        ]);
    }
    md.line("");
}

/// `value ± stat ± syst`.
pub(super) fn pm2(v: Option<f64>, stat: Option<f64>, syst: Option<f64>) -> String {
    match (v, syst) {
        (Some(_), Some(y)) if y.is_finite() && y > 0.0 => {
            format!("{} ± {} (syst)", pm(v, stat), short(y))
        }
        _ => pm(v, stat),
    }
}

fn test_cell(c: &ClaimRow) -> String {
    let Some(t) = &c.test else {
        return "— (no collapse: the estimate is the test)".into();
    };
    match (t.s_paper, t.s_free) {
        (Some(sp), Some(sf)) => format!(
            "S = {} at the paper's exponents vs {} at the best ({:.1} σ from the best)",
            pm(Some(sp), t.s_paper_se),
            short(sf),
            t.distance.unwrap_or(f64::NAN)
        ),
        _ => format!("no test: {}", t.reason.clone().unwrap_or_default()),
    }
}

fn claims(md: &mut Md, out: &AnalysisOutput) {
    md.para("## Does this run reproduce the paper?");
    md.para("Each claim of the paper beside the paper's own test and the program's estimate. *Paper's test*: the collapse measure S (about 1 when the curves agree within their errors) with the exponents the paper's figure uses, on the curves and regions of the program's free collapse, beside the best S those curves allow and the distance between the two in standard deviations of the free collapse. *This run*: the free estimate ± its statistical error (jackknife over blocks of realizations) ± its systematic error (the largest shift under the alternative rules and coarse-graining variants listed under *Methods*). *Verdict*: the distance to the paper's value in combined standard deviations (statistical, systematic and the paper's quoted error), agrees within 2; not testable when the data are too thin, with the reason. A disagreement with a sticky-gas law reads *disagrees with the asymptotic law, as the sticky gas does at the same N and t* when the same estimator on the study's sticky case, over the same windows, gives the same number within two combined standard deviations of their difference (see *The sticky control*); it reads *the sticky gas at the same N and t deviates the same way, P% as far* when the two differ beyond that by less than half the distance to the law: most of the distance is a correction to scaling the two share, and the difference is stated beside it. A statement that is not a number (sigma constant for a while) *holds* or *does not hold*, with what the data show. A verdict says *but* (or adds after a semicolon) when the best free collapse of its scaling form has S above 2 by more than twice its statistical error (the form itself does not hold; the shift of S under the alternative rules is shown beside it), or when the delta dependence at fixed m is not one exponent.");
    md.table(&[
        "claim",
        "figure",
        "paper's test",
        "this run",
        "paper",
        "verdict",
    ]);
    for c in &out.claims {
        md.row(&[
            md_escape(&c.statement),
            c.figure.clone(),
            md_escape(&test_cell(c)),
            format!("{}: {}", md_escape(&c.symbol), pm2(c.value, c.stat, c.syst)),
            pm(c.paper, c.paper_uncertainty),
            md_escape(&claims::verdict_text(&c.verdict, &c.qualifiers)),
        ]);
    }
    md.line("");
    let caveats: Vec<&ClaimRow> = out.claims.iter().filter(|c| c.caveat.is_some()).collect();
    if !caveats.is_empty() {
        md.para("Caveats on the verdicts:");
        for c in caveats {
            md.line(&format!(
                "- {} ({}): {}.",
                md_escape(&c.symbol),
                c.figure,
                md_escape(c.caveat.as_deref().unwrap_or(""))
            ));
        }
        md.line("");
    }
}

fn exponents(md: &mut Md, out: &AnalysisOutput) {
    md.para("## Exponents");
    md.para(&format!(
        "Uncertainties: {}; the systematic error (syst) is the largest shift under the alternative rules and coarse-graining variants listed under *Methods*. *Determined* means the value is a result by the rules under *Methods*, not that it agrees with the paper (that is the last column); `unreliable` means a number came out but the data do not support it as a result (the reason is given below the table); `insufficient data` means no number.",
        out.uncertainty_method
    ));
    md.table(&[
        "quantity",
        "scaling relation",
        "this run",
        "error from",
        "paper",
        "determined?",
        "vs paper",
    ]);
    let rows: Vec<&Row> = SUMMARY
        .iter()
        .filter_map(|id| out.row(*id))
        .chain(out.rows.iter().filter(|r| {
            r.kind == Kind::Exponent && (!SUMMARY.contains(&r.id.id) || r.id.case.is_some())
        }))
        .collect();
    for r in &rows {
        md.row(&[
            md_escape(&r.symbol),
            md_escape(&r.description),
            pm2(r.value, r.uncertainty, r.systematic),
            error_source(r),
            pm(r.paper_value, r.paper_uncertainty),
            status_word(r),
            md_escape(&verdict_word(r)),
        ]);
    }
    md.line("");
    md.para("Why an exponent is not determined:");
    for r in rows.iter().filter(|r| r.status != Status::Ok) {
        md.line(&format!(
            "- **{}** ({}): {}.",
            md_escape(&r.symbol),
            r.status.label(),
            md_escape(r.reason.as_deref().unwrap_or("no reason recorded"))
        ));
    }
    md.line("");
}

fn crossovers(md: &mut Md, out: &AnalysisOutput) {
    md.para("## Crossover times");
    md.para("`t_c`: end of the early transient (clusters of size m_ref compact); `t1`: sigma(m_ref) reaches delta^2; `t_f`: W_f(m_ref) rises (rules under *Methods*).");
    md.table(&["quantity", "estimate", "error from", "status"]);
    for r in out.rows.iter().filter(|r| r.kind == Kind::Crossover) {
        let status = match r.status {
            Status::Ok => "determined".to_string(),
            _ => format!(
                "{}: {}",
                r.status.label(),
                r.reason.clone().unwrap_or_default()
            ),
        };
        md.row(&[
            md_escape(&r.symbol),
            pm(r.value, r.uncertainty),
            error_source(r),
            md_escape(&status),
        ]);
    }
    md.line("");
}

fn checks(md: &mut Md, out: &AnalysisOutput) {
    md.para("## Consistency checks");
    md.para("Each relation is a difference of the program's own estimates that should vanish; with jackknife replicas its error includes the correlation of the terms (they come from the same realizations), otherwise the terms' fit errors are added in quadrature.");
    md.table(&["relation", "difference", "verdict", "note"]);
    for r in out.rows.iter().filter(|r| r.kind == Kind::Check) {
        md.row(&[
            md_escape(r.relation.as_deref().unwrap_or(r.id.id.name())),
            pm2(r.value, r.uncertainty, r.systematic),
            md_escape(
                &r.verdict
                    .as_ref()
                    .map_or(String::new(), |v| claims::verdict_text(v, &r.qualifiers)),
            ),
            md_escape(r.reason.as_deref().unwrap_or("")),
        ]);
    }
    md.line("");
}

/// What an estimate that no variant moves says about its systematic error: the choices
/// it depends on, those no variant varies apart.
fn unmoved_text(depends: &[String], unvaried: &[String]) -> String {
    let varied: Vec<&str> = (depends.iter())
        .filter(|d| !unvaried.contains(d))
        .map(String::as_str)
        .collect();
    let mut text = "no rule or coarse-graining variant moves it".to_string();
    if !varied.is_empty() {
        text += &format!(
            "; the variants vary {} without moving it",
            varied.join(", ")
        );
    }
    if unvaried.is_empty() {
        if depends.is_empty() {
            text += "; the choices it depends on are not known to the analysis";
        }
    } else {
        text += &format!(
            "; it depends on {}, which no variant varies",
            unvaried.join(", ")
        );
    }
    text
}

/// A shift in units of the statistical error (`+1.2σ`), or as a number without one;
/// `none` where there is no shift.
fn sigmas(c: Option<&MoveCell>, none: &str) -> String {
    match c {
        Some(c) if c.shift == 0.0 => "0".into(),
        Some(MoveCell {
            sigmas: Some(x), ..
        }) if x.abs() < 0.005 => format!("{x:+.1e}σ"),
        Some(MoveCell {
            sigmas: Some(x), ..
        }) => format!("{x:+.2}σ"),
        Some(c) => format!(
            "{}{} (no stat. error)",
            if c.shift > 0.0 { "+" } else { "" },
            short(c.shift)
        ),
        None => none.into(),
    }
}

/// A cell of a variant's column: no value under a measured variant, not measured.
fn variant_cell(c: Option<&MoveCell>, v: &CoarseVariant) -> String {
    sigmas(
        c,
        if v.measured {
            "no value"
        } else {
            "not measured"
        },
    )
}

fn moves(md: &mut Md, out: &AnalysisOutput) {
    let t = &out.moves;
    md.para("## Which choice moves what");
    if t.choices.is_empty() {
        md.para("No coarse-graining variants in this study (`[observe.variants]` in its configuration): the systematic errors come from the alternative rules alone.");
    } else {
        md.para("Every estimate that a coarse-graining variant moves: its shift (variant minus nominal) under each variant in units of its statistical error, the largest shift under an alternative rule, and the choice, rule or coarse graining, that moves it most (that shift is its systematic error). *no value*: the estimate has no value on the variant's tables; *not measured*: the run has no tables of the variant. Variants are described under *Methods*.");
        let mut head = vec!["quantity".to_string(), "this run".to_string()];
        head.extend(t.choices.iter().map(|c| format!("`{}`", c.name)));
        head.extend(["rules (largest)".to_string(), "moved most by".to_string()]);
        md.table(&head.iter().map(String::as_str).collect::<Vec<_>>());
        for r in &t.rows {
            let mut cells = vec![md_escape(&r.symbol), pm(r.value, r.stat)];
            let coarse = r.coarse.iter().zip(&t.choices);
            cells.extend(coarse.map(|(c, v)| variant_cell(c.as_ref(), v)));
            cells.push(sigmas(r.rules.as_ref(), "—"));
            cells.push(r.most.as_ref().map_or("—".into(), |m| {
                format!("{} ({})", md_escape(&m.choice), sigmas(Some(m), "—"))
            }));
            md.row(&cells);
        }
        md.line("");
    }
    if !t.rules_only.is_empty() {
        let keys: Vec<String> = t.rules_only.iter().map(|k| format!("`{k}`")).collect();
        md.para(&format!(
            "Moved by alternative rules but by no coarse-graining variant: {}.",
            keys.join(", ")
        ));
    }
    if t.unmoved.is_empty() {
        return;
    }
    md.para("Estimates no variant moves (a systematic error of exactly zero), with the choices they depend on:");
    for u in &t.unmoved {
        let text = if u.alternatives == 0 {
            "no rule or coarse-graining variant gives a value: its systematic error is unknown"
                .to_string()
        } else {
            unmoved_text(&u.depends, &u.unvaried)
        };
        md.line(&format!(
            "- **{}** (`{}`): {}.",
            md_escape(&u.symbol),
            u.id,
            md_escape(&text)
        ));
    }
    md.line("");
}

fn details(md: &mut Md, out: &AnalysisOutput) {
    md.para("## Details per estimate");
    md.line("Each estimate is combined from components (per case, per size, per fixed time). `q` is chi2/dof of a power-law fit or the collapse measure S at its minimum.");
    for r in out.rows.iter().filter(|r| r.kind != Kind::Check) {
        md.line("");
        md.para(&format!(
            "### {} (`{}`): {} ({})",
            md_escape(&r.symbol),
            r.id,
            pm2(r.value, r.uncertainty, r.systematic),
            r.status.label()
        ));
        md.line(&format!("Method: {}.", md_escape(&r.method)));
        if let Some(w) = &r.reason {
            md.line("");
            md.line(&format!("Status: {}.", md_escape(w)));
        }
        if let Some(y) = r.systematic {
            md.line("");
            match &r.systematic_by {
                Some(by) => md.line(&format!("Systematic: {} (largest shift: {by}).", short(y))),
                None => md.line(&format!(
                    "Systematic: {}: {}.",
                    short(y),
                    md_escape(&unmoved_text(&r.systematic_depends, &r.systematic_unvaried))
                )),
            }
        }
        for n in &r.notes {
            md.line("");
            md.line(&format!("Note: {}.", md_escape(n)));
        }
        parts(md, r);
    }
    md.line("");
}

fn parts(md: &mut Md, r: &Row) {
    let parts: Vec<&Part> = r.parts.iter().filter(|p| p.range.is_some()).collect();
    if parts.is_empty() {
        return;
    }
    md.line("");
    md.table(&["component", "value", "range", "points", "q", "status"]);
    for p in parts {
        let rg = p.range.as_ref().map_or(String::new(), |g| {
            format!("{} in [{}, {}]", g.variable, short(g.lo), short(g.hi))
        });
        let st = match p.status {
            Status::Ok => "determined".to_string(),
            _ => format!(
                "{}: {}",
                p.status.label(),
                p.reason.clone().unwrap_or_default()
            ),
        };
        md.row(&[
            md_escape(&p.who()),
            pm(Some(p.value), p.se.is_finite().then_some(p.se)),
            rg,
            p.range.as_ref().map_or(0, |g| g.points).to_string(),
            p.quality.map_or("—".into(), |q| format!("{q:.2}")),
            md_escape(&st),
        ]);
    }
}

fn methods(md: &mut Md, out: &AnalysisOutput) {
    md.para("## Methods");
    for line in METHODS {
        md.line(line);
    }
    md.line("");
    md.para("**Systematic errors.** Every estimate is made again on the full data with one rule at a time set to an alternative value, and on the tables of each coarse-graining variant the study measured in the same realizations; the systematic error is the largest shift from the nominal value. The rules:");
    for v in crate::estimate::systematic::ALTERNATIVE_RULES {
        md.line(&format!("- {}", v.name));
    }
    md.line("");
    if out.moves.choices.is_empty() {
        md.para("The study measured no coarse-graining variants (`[observe.variants]`): the cluster separator, the transition interval, the successor rule and the rates' intervals are the nominal ones only, and enter no systematic error.");
    } else {
        md.para("The coarse-graining variants (each changes one choice; nominal in parentheses):");
        for c in &out.moves.choices {
            let measured = if !c.measured {
                " — not measured: the run has none of its tables".to_string()
            } else if c.not_measured.is_empty() {
                String::new()
            } else {
                format!(
                    " — not measured for {} (no tables there)",
                    c.not_measured.join(", ")
                )
            };
            md.line(&format!(
                "- `{}`: {}{}",
                c.name,
                md_escape(&c.description),
                md_escape(&measured)
            ));
        }
        md.line("");
    }
    let c = &out.config;
    md.para(&format!(
        "Settings: reference sizes {:?} (m_ref = {}); a mean is used with at least {} samples behind it and a relative error of at most {}; compact when sigma/<u_c^2> < {}; sigma collapses up to {} t1; power-law windows of at least {} points whose local slopes agree within {} sigma + {} x max(|slope|, 0.5), unreliable below {} decade(s); collapses need {} overlapping points, curves of {} points, S <= {}; sizes in collapses over m from {} (small-m fits from {}), at least {}x apart, at most {}; small-m region m < min(m*/{}, m_x) with m_x where N falls below {} x the sticky-gas distribution, large-m region m > {} m*; W_f points need {} fragmentations; velocity cusp fitted to r = {} L_v; figures at delta = {} (Fig. 6: {}), fixed time {}.",
            c.reference_sizes,
            c.reference_sizes.first().copied().unwrap_or(f64::NAN),
            c.min_count,
            c.max_rel_err,
            c.coherence_ratio,
            c.sigma_collapse_span,
            c.window.min_points,
            c.window.k_sigma,
            c.window.rel_tol,
            c.min_decades,
            c.min_overlap,
            c.min_curve_points,
            c.max_collapse_s,
            c.min_collapse_size,
            c.small_m_min_size,
            c.size_ratio,
            c.max_sizes,
            c.small_m_margin,
            c.excess_factor,
            c.large_m_margin,
            c.min_events,
            c.velocity_cusp_span,
            c.reference_delta,
            c.fragmentation_delta,
            c.fixed_time
    ));
}

fn figures(md: &mut Md, out: &AnalysisOutput) {
    md.para("## Figures");
    md.para("Drawn by `granular figures DIR` (PNG and SVG side by side). Log-log axes in reduced units; error bars are the tables' jackknife standard errors. Filled markers: the points an estimate used; open markers: the same data outside its fit range or collapse region. Solid lines: the program's own fits, over their fit ranges, in the colour of their data. Dashed lines: theory and guides (delta^2 levels, t1, Haff's law, the exact sticky-gas f(z) and energy constant).");
    for (f, info) in out.figures.iter().zip(crate::figures::catalog()) {
        md.line(&format!(
            "- [{}]({f}) ([svg]({}))",
            info.caption,
            f.replace(".png", ".svg")
        ));
    }
    md.line("");
    md.para("## Notes");
    for n in &out.notes {
        md.line(&format!("- {n}"));
    }
}

const METHODS: &[&str] = &[
    "**Regimes** (module `regime`). Every scaling form is fitted only inside its regime, located from the data by these rules:",
    "",
    "- *End of the early transient*, `t_c(m)`: the time after which `<sigma>(m,t) < <u_c^2>(m,t)/2` at every later observation (log-log interpolation between the bracketing times). Before it the coarse-grained clusters of size m are chance groupings whose internal velocity spread is as large as their centre-of-mass motion, and sigma follows the cooling of the gas (the Haff regime and the formation of clusters), not the power law of compact clusters (the paper: \"when sigma is much smaller than u_c^2 the cluster is compact\"). The `t_c` of a case is `t_c(m_ref)`; it is the lower end of every fit in time that is not resolved in m (energy, M_max, sigma_max) and of the times in the large-m collapse.",
    "- *Velocity fluctuations of order delta^2*, `t1(delta, m)`: the time after which `<sigma>(m,t) < delta^2` for good, searched from `t_c(m)` on. Power laws of sigma (and sigma_max) are fitted for `t_c <= t < t1`; the sigma collapses use `t_c <= t <= sigma_collapse_span t1` (the power law, the crossover and the start of the plateau: the same scaled time for every curve if the scaling holds; later sigma of these sizes decays again); `t1(delta, m_ref)` is the crossover of the report; fragmentation rates are collapsed for `t >= t1(delta, m)`, where they rise.",
    "- *Fragmenting sizes*, `m*(t, delta)`: the same line of the (t, m) plane at fixed t, the size above which `<sigma>(m,t) > delta^2` at every larger size (binned sigma). The large-m collapse uses `m >= max(min_collapse_size, large_m_margin m*)` up to the largest size still compact. When sigma < delta^2 at every resolved size, m* is unresolved and that time gives no small-m or large-m region.",
    "- *Fragmentation products*, `m_x(t, delta)`: scanning up from the smallest size, where N(m,t) first falls below `excess_factor` times the exact sticky-gas aggregate distribution t^(-4/3) f(m/t^(2/3)) (computed from Frachebourg's solution, not fitted). Small-m distributions (tau, alpha, beta) use `small_m_min_size <= m < min(m*/small_m_margin, m_x)` (singletons excluded). At late times sigma falls below delta^2 even for clusters beyond the sticky mass scale whose numbers are still those of the sticky gas (independent of delta, as the paper observes in its Fig. 7b), so m* alone would put the sticky part of the distribution into the small-m region. The sticky curve only bounds the small-m region; the large-m collapse, which tests the sticky scaling, is not selected by agreement with it.",
    "",
    "**Points.** A mean enters a fit or a collapse only with `min_count` samples behind it and a relative standard error of at most `max_rel_err` (the standard error of ln y is stderr/mean, which is meaningless for worse-known means); a fragmentation rate only with `min_events` fragmentations seen. Only the schedule's base times enter anything: the `t + dt` partner of a base time (the same realizations one time unit later) serves the transition rates only.",
    "",
    "**Rates on a time axis.** A transition-rate row of base time t averages every interval [t', t' + dt] from t up to the next base time (at most `observe.rates.max_intervals`, 16 by default); its tables give the span [t_from, t_to] those intervals cover. Wherever a rate is a function of time (the W_f curves, the W_f collapse, the rise time t_f, Figs. 5 and 6) it sits at the middle of that span, (t_from + t_to)/2 (at t in tables without the span, from older runs); beside sigma at the same observation time (the inset of Fig. 5) it is drawn at its base time t, and rows are matched to the other tables by t.",
    "",
    "**Power-law fits.** Weighted least squares of ln y on ln x with weights (mean/stderr)^2; the slope error is scaled by the Birge ratio sqrt(chi2/dof) when it exceeds 1. *Fit-range rule*: inside the regime, among all windows of consecutive points (at least the minimum number), keep those whose two-point local slopes all agree with the window's fitted slope within k sigma plus a relative tolerance and whose chi2/dof passes 1 + 3 sqrt(2/dof), and (five points or more) whose quadratic term in (ln x, ln y) is within 3 standard errors of zero; the widest (in ln x) is used. For tau the window must start at one of the two smallest sizes; <u_c^2> is fitted over the last decade of its usable times (the paper's law holds \"at large t\"), without a window choice. A fit is *unreliable* when its window spans less than `min_decades` decades, when no window passes the chi2 test, or when its slope error exceeds max(25% of the slope, 0.1).",
    "",
    "**Collapses.** For each scaled point and each other curve, the other curve is evaluated at its abscissa by its cubic spline interpolant (not-a-knot ends) through its own points, with the variance from the spline's weights; each such term counts with an overlap weight rising smoothly from 0 half a point spacing outside the other curve's range to 1 half a spacing inside; `S = sum w (Y - Y_q)^2 / (dY^2 + dY_q^2) / sum w` (after Houdayer & Hartmann, PRB 70, 014418 (2004); Bhattacharjee & Seno, J. Phys. A 34, 6375 (2001)). S ~ 1 is a collapse within errors. S is smooth in the exponents (linear interpolation with a hard overlap rule has kinks and jumps where points cross nodes or enter the overlap, which pinned minima to the observation times). Minimised by a grid scan of the stated search box, then golden-section (one parameter) or Nelder-Mead (two); the fit-based error is where S rises by max(S_min, 1)/N (N overlap points), from the Hessian. A collapse is *unreliable* when its minimum lies at the edge of the search box, when S_min > `max_collapse_s`, when fewer than three curves overlap (two curves always match by a shift), when the minimum has no curvature, or (two parameters) when the parameters are correlated beyond `max_correlation` (the data fix only a combination).",
    "",
    "**Combination and status.** An estimate is the inverse-variance weighted mean (Birge-scaled) of its `ok` components; components left out are listed as notes. With no `ok` component it is the mean of the unreliable ones and is unreliable; with no component it is `insufficient data`. Quantities computed from other estimates (x2, the checks, alpha and beta through the sizes exponents they take from sigma) inherit an unreliable status.",
    "",
    "**Uncertainties.** Realizations are grouped into G blocks (`realization mod G`); replica g is every table recomputed from the accumulator state with block g left out. Every estimate is recomputed on every replica with the fit ranges, families and regions chosen on the full data, and `SE^2 = (G-1)/G sum_g (theta_g - theta_bar)^2`. This includes the correlations between times, sizes and cases (same realizations), which the fit-based errors ignore. Where fewer than two replicas give a value the fit-based error is kept and the table says so.",
];
