//! The paper's claims and the verdict on each: does the data agree?
//!
//! A [`Claim`] names a statement of the paper, the figure that shows it, the
//! program's own free estimate of the quantity it is about, and (for a scaling form)
//! the paper's own test: the collapse measure with the paper's exponents
//! ([`EstimateId::form`]), beside the best free collapse on the same curves.
//! Each family module lists its claims (`CLAIMS`); [`verdict`] compares the estimate
//! with the paper's value in combined standard deviations:
//!
//! `d = (value - paper) / sqrt(stat^2 + syst^2 + paper_err^2)`,
//!
//! `stat` the jackknife error, `syst` the largest shift of the estimate under the
//! alternative rules of [`crate::estimate::systematic`], `paper_err` the paper's
//! quoted error (0 where it quotes none). `|d| <= 2` agrees; `|d| > 2` disagrees.
//! Agreement within a combined uncertainty above `max(25% of the paper's value, 0.1)`
//! (the rule that makes an estimate "not determined") says nothing: such a claim is
//! *not testable*, with the size of the uncertainty as the reason; a disagreement
//! beyond it still stands.
//! An estimate that does not exist, or is unreliable because the data are too thin
//! (window under a decade, too few curves, error above 25%, ...), makes the claim
//! *not testable at this statistics*, with the reason. A poor fit or a failed collapse
//! is not thinness: the verdict is given, and the caveat beside it.
//!
//! [`judge`] gives the verdict of an estimate among all the others of its analysis
//! ([`Measured`]: each with its statistical and systematic error):
//!
//! - A statement that is not a number (sigma "constant for a while") is judged by its
//!   family's own rule ([`Judge::Verdict`]): *holds* or *fails*, with the finding in
//!   words.
//! - A disagreement with a value the paper takes from the sticky gas's asymptotic laws
//!   (`M_max ~ t^(2/3)`, the large-m collapse) is *disagrees like the sticky gas* when
//!   the same estimator on the sticky control over the same windows
//!   ([`crate::estimate::controls`]) gives the same number within two combined
//!   standard deviations of their difference (jackknifed together, so their
//!   correlation counts), and that error is small enough to tell the sticky value from
//!   the paper's (twice it below the distance to the paper's value): the finite-`N`,
//!   finite-`t` corrections of the sticky gas, not a property of the inelastic gas.
//! - Qualifiers ([`Qualifier`]) say what the distance to the paper's number does not:
//!   the best free collapse of a scaling form fails (`S` above 2 by more than twice
//!   its statistical error: the form itself does not hold, whatever its exponent), or the
//!   dependence the form claims is not one exponent (its family's
//!   [`Judge::Qualifier`]).

use serde::Serialize;

use super::id::EstimateId;
use super::id::{Key, PaperValue};
use super::types::{Estimate, Flaw, Status};
use crate::data::text::short;

/// One claim of the paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Claim {
    /// The statement, as the paper makes it.
    pub statement: &'static str,
    /// Where the paper shows it.
    pub figure: &'static str,
    /// The program's own estimate of the quantity.
    pub estimate: EstimateId,
    /// The paper's own test (a collapse at its exponents), when the claim is a
    /// scaling form.
    pub test: Option<EstimateId>,
}

/// The verdict on a claim.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum Verdict {
    /// Within two combined standard deviations.
    Agrees {
        /// The distance in combined standard deviations.
        sigma: f64,
    },
    /// More than two combined standard deviations apart.
    Disagrees {
        /// The distance in combined standard deviations.
        sigma: f64,
    },
    /// The data cannot test it.
    NotTestable {
        /// Why.
        why: String,
    },
    /// More than two combined standard deviations from the paper's value, an
    /// asymptotic law of the sticky gas, while the same estimator on the sticky control
    /// at the same `N` and times gives the same number (module docs).
    DisagreesLikeSticky {
        /// The distance to the paper's value in combined standard deviations.
        sigma: f64,
        /// The sticky control's estimate.
        sticky: f64,
        /// Its statistical error.
        sticky_se: Option<f64>,
        /// This estimate minus the sticky one.
        offset: f64,
        /// The combined (statistical and systematic) error of the difference.
        offset_se: f64,
    },
    /// More than two combined standard deviations from an asymptotic law of the sticky
    /// gas, and from the sticky control by more than two combined standard deviations
    /// of their difference, but by less than half the distance to the law (the sticky
    /// control deviates the same way, between half and one and a half times as far):
    /// most of the distance is a correction to scaling the two share, the difference
    /// the inelastic gas's own.
    DisagreesMostlyLikeSticky {
        /// The distance to the paper's value in combined standard deviations.
        sigma: f64,
        /// The sticky control's estimate.
        sticky: f64,
        /// Its statistical error.
        sticky_se: Option<f64>,
        /// This estimate minus the sticky one.
        offset: f64,
        /// The combined (statistical and systematic) error of the difference.
        offset_se: f64,
        /// The sticky control's distance to the law as a fraction of this estimate's.
        share: f64,
    },
    /// A statement that is not a number, borne out by the data.
    Holds {
        /// What the data show, in words.
        finding: String,
    },
    /// A statement that is not a number, not borne out by the data.
    Fails {
        /// What the data show, in words.
        finding: String,
    },
}

impl Verdict {
    /// Text for reports: `agrees (0.8 sigma)`.
    #[must_use]
    pub fn text(&self) -> String {
        match self {
            Verdict::Agrees { sigma } => format!("agrees ({:.1} σ)", sigma.abs()),
            Verdict::Disagrees { sigma } => format!("**disagrees** ({:.1} σ)", sigma.abs()),
            Verdict::NotTestable { why } => format!("not testable: {why}"),
            Verdict::DisagreesLikeSticky {
                sigma,
                sticky,
                sticky_se,
                offset,
                offset_se,
            } => format!(
                "**disagrees** with the asymptotic law ({:.1} σ), as the sticky gas does at the same N and t (sticky: {}; difference {}, {:.1} σ)",
                sigma.abs(),
                pm(Some(*sticky), *sticky_se),
                pm(Some(*offset), Some(*offset_se)),
                (offset / offset_se).abs()
            ),
            Verdict::DisagreesMostlyLikeSticky {
                sigma,
                sticky,
                sticky_se,
                offset,
                offset_se,
                share,
            } => format!(
                "**disagrees** with the asymptotic law ({:.1} σ); the sticky gas at the same N and t deviates the same way, {:.0}% as far (sticky: {}): a correction to scaling the two share, and the inelastic gas differs from it by {} ({:.1} σ)",
                sigma.abs(),
                100.0 * share,
                pm(Some(*sticky), *sticky_se),
                pm(Some(*offset), Some(*offset_se)),
                (offset / offset_se).abs()
            ),
            Verdict::Holds { finding } => format!("holds: {finding}"),
            Verdict::Fails { finding } => format!("**does not hold**: {finding}"),
        }
    }
}

/// What a verdict's distance to the paper's number does not say (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "qualifier", rename_all = "snake_case")]
pub enum Qualifier {
    /// The best free collapse of the form's curves has `S` above 2 by more than twice
    /// its statistical error: the form itself does not hold within errors.
    FormFails {
        /// `S` at the free minimum.
        s_free: f64,
        /// Its statistical error.
        s_free_se: f64,
        /// Its systematic error (how far the alternative rules move it), when known.
        s_free_syst: Option<f64>,
        /// The case the collapse was made on, when it is one case's (`eta`'s is the
        /// collapse over sizes of the fragmentation delta's case).
        on: Option<String>,
    },
    /// The dependence on `delta` at fixed `m` that one scaling form would make one
    /// exponent differs between sizes beyond its errors.
    NoSingleForm {
        /// The smallest size.
        m_from: f64,
        /// Its exponent.
        from: f64,
        /// Its error.
        from_se: Option<f64>,
        /// The largest size in the form's region.
        m_to: f64,
        /// Its exponent.
        to: f64,
        /// Its error.
        to_se: Option<f64>,
        /// Their difference in combined standard deviations of the difference.
        apart: f64,
        /// The decades of `delta` the exponents are measured over.
        decades: f64,
        /// The size exponent the amplitude exponent was measured with, if fixed.
        size_exponent: Option<f64>,
    },
}

impl Qualifier {
    /// Text for reports.
    #[must_use]
    pub fn text(&self) -> String {
        match self {
            Qualifier::FormFails {
                s_free,
                s_free_se,
                s_free_syst,
                on,
            } => {
                let on = on.as_deref().map_or(String::new(), |c| format!(" on {c}"));
                let syst = s_free_syst
                    .filter(|y| y.is_finite() && *y > 0.0)
                    .map_or(String::new(), |y| {
                        format!("; the alternative rules move it by up to {}", short(y))
                    });
                format!(
                    "the best collapse fails (S = {} at its free minimum{on}{syst}): the form itself does not hold within errors",
                    pm(Some(*s_free), Some(*s_free_se))
                )
            }
            Qualifier::NoSingleForm {
                m_from,
                from,
                from_se,
                m_to,
                to,
                to_se,
                apart,
                decades,
                size_exponent,
            } => {
                let way = if from > to { "falls" } else { "rises" };
                let fixed = size_exponent.map_or(String::new(), |b| {
                    format!(
                        "; the amplitude exponent is measured with the size scale fixed at delta^{} (2/x2)",
                        short(b)
                    )
                });
                format!(
                    "no single scaling form: the delta exponent at fixed m {way} from {} (m = {}) to {} (m = {}), {apart:.1} σ apart, over deltas spanning {decades:.1} decades{fixed}",
                    pm(Some(*from), *from_se),
                    short(*m_from),
                    pm(Some(*to), *to_se),
                    short(*m_to)
                )
            }
        }
    }
}

/// A verdict with its qualifiers, as one line of text: `agrees (0.4 σ), but the best
/// collapse fails (S = 7.5 ± 0.3 at its free minimum): ...`.
#[must_use]
pub fn verdict_text(v: &Verdict, qualifiers: &[Qualifier]) -> String {
    let mut t = v.text();
    for q in qualifiers {
        let joint = if matches!(v, Verdict::Agrees { .. } | Verdict::Holds { .. }) {
            ", but "
        } else {
            "; "
        };
        t.push_str(joint);
        t.push_str(&q.text());
    }
    t
}

/// `value ± error` with the error to two significant digits and the value to the same
/// decimal place (`2.95 ± 0.12`, `207 ± 17`); scientific notation for tiny or huge
/// values.
#[must_use]
pub fn pm(v: Option<f64>, u: Option<f64>) -> String {
    match (v, u) {
        (Some(v), Some(u)) if u.is_finite() && u > 0.0 && v.is_finite() => {
            let a = v.abs().max(u);
            if !(1e-3..1e5).contains(&a) {
                return format!("{v:.3e} ± {u:.2e}");
            }
            // decimals so that the error shows two significant digits
            let d = (1.0 - u.log10().floor()).max(0.0) as usize;
            format!("{v:.d$} ± {u:.d$}")
        }
        (Some(v), _) => short(v),
        _ => "—".to_string(),
    }
}

/// An estimate with its errors, as the verdicts see it.
#[derive(Debug, Clone, Copy)]
pub struct Measured<'a> {
    /// The estimate.
    pub estimate: &'a Estimate,
    /// Its statistical error (jackknife, else fit-based).
    pub stat: Option<f64>,
    /// Its systematic error.
    pub syst: Option<f64>,
}

impl Measured<'_> {
    /// Its key.
    #[must_use]
    pub fn key(&self) -> &Key {
        &self.estimate.key
    }

    /// `sqrt(stat^2 + syst^2)`, when there is a statistical error.
    #[must_use]
    pub fn error(&self) -> Option<f64> {
        let s = self.stat.filter(|v| v.is_finite())?;
        let y = self.syst.filter(|v| v.is_finite()).unwrap_or(0.0);
        Some(s.hypot(y))
    }
}

/// The estimate with this key among `all`.
#[must_use]
pub fn find<'a, 'b>(all: &'b [Measured<'a>], key: &Key) -> Option<&'b Measured<'a>> {
    all.iter().find(|m| m.key() == key)
}

/// A rule of a family for the verdict on one of its estimates.
#[derive(Debug, Clone, Copy)]
pub enum Judge {
    /// The verdict of a statement that is not a number, by its own rule.
    Verdict(EstimateId, fn(&Measured<'_>, &[Measured<'_>]) -> Verdict),
    /// A qualifier of the verdict, when it applies.
    Qualifier(
        EstimateId,
        fn(&Measured<'_>, &[Measured<'_>]) -> Option<Qualifier>,
    ),
}

/// The verdict on `m` (none when the paper gives no value and no rule judges it) and
/// its qualifiers, among all the estimates of the analysis (module docs).
#[must_use]
pub fn judge(m: &Measured<'_>, all: &[Measured<'_>]) -> (Option<Verdict>, Vec<Qualifier>) {
    let e = m.estimate;
    let global = e.key.case.is_none();
    let judges = super::FAMILIES.iter().flat_map(|f| f.judges.iter());
    let own = judges.clone().find_map(|j| match j {
        Judge::Verdict(id, rule) if global && *id == e.key.id => Some(*rule),
        _ => None,
    });
    let verdict = match own {
        Some(rule) => Some(rule(m, all)),
        None if e.paper.is_some() => {
            let v = verdict(e, m.stat, m.syst);
            Some(if global { like_sticky(v, e, all) } else { v })
        }
        None => None,
    };
    let mut qualifiers = Vec::new();
    if verdict.is_some() && global {
        qualifiers.extend(form_fails(e, all));
        qualifiers.extend(judges.filter_map(|j| match j {
            Judge::Qualifier(id, rule) if *id == e.key.id => rule(m, all),
            _ => None,
        }));
    }
    (verdict, qualifiers)
}

/// A disagreement becomes [`Verdict::DisagreesLikeSticky`] when the sticky control's
/// offset from `e` is zero within two combined standard deviations, and
/// [`Verdict::DisagreesMostlyLikeSticky`] when it is not but the offset is less than
/// half the distance to the paper's value.
fn like_sticky(v: Verdict, e: &Estimate, all: &[Measured<'_>]) -> Verdict {
    let Verdict::Disagrees { sigma } = v else {
        return v;
    };
    let offset_key = Key::of_case(EstimateId::STICKY_OFFSET, e.key.id.name());
    let Some(off) = find(all, &offset_key) else {
        return v;
    };
    let (Some(offset), Some(offset_se)) = (off.estimate.value, off.error()) else {
        return v;
    };
    let sticky = off
        .estimate
        .inputs
        .get(1)
        .and_then(|k| find(all, k))
        .and_then(|s| Some((s.estimate.value?, s.stat)));
    // the comparison must resolve the disagreement: twice the difference's error below
    // the distance to the paper's value, else matching the sticky gas means nothing
    let deviation = e.value.zip(e.paper).map_or(0.0, |(v, p)| v - p.value);
    let gap = deviation.abs();
    let Some((sticky, sticky_se)) = sticky.filter(|_| offset_se > 0.0 && 2.0 * offset_se < gap)
    else {
        return v;
    };
    // the sticky control's own deviation from the law, as a fraction of this one's
    let share = (deviation - offset) / deviation;
    if offset.abs() <= 2.0 * offset_se {
        Verdict::DisagreesLikeSticky {
            sigma,
            sticky,
            sticky_se,
            offset,
            offset_se,
        }
    } else if offset.abs() < 0.5 * gap {
        Verdict::DisagreesMostlyLikeSticky {
            sigma,
            sticky,
            sticky_se,
            offset,
            offset_se,
            share,
        }
    } else {
        v
    }
}

/// `S` of the best free collapse above which a form does not hold, when it exceeds
/// it by twice its statistical error.
pub const FORM_FAILS_S: f64 = 2.0;

/// [`Qualifier::FormFails`] for the estimate of a claim whose paper's test has a free
/// collapse with `S > FORM_FAILS_S + 2 se`, `se` the statistical error of `S`. The
/// systematic error is not part of the test: it is the largest shift of `S` under the
/// alternative rules, with no sign, and those rules pick other curves or regions (a
/// collapse over other sizes is another test of the form, not an error of this one);
/// it is shown beside the value.
fn form_fails(e: &Estimate, all: &[Measured<'_>]) -> Option<Qualifier> {
    let test = super::FAMILIES
        .iter()
        .flat_map(|f| f.claims.iter())
        .find(|c| c.estimate == e.key.id)?
        .test?;
    let s = find(all, &Key::of_case(EstimateId::FREE_COLLAPSE_S, test.name()))?;
    let s_free = s.estimate.value?;
    let s_free_se = s.stat.filter(|v| v.is_finite())?;
    (s_free - FORM_FAILS_S > 2.0 * s_free_se).then_some(Qualifier::FormFails {
        s_free,
        s_free_se,
        s_free_syst: s.syst,
        on: s.estimate.parts.first().and_then(|p| p.case.clone()),
    })
}

/// The combined standard deviation of an estimate against the paper's value.
#[must_use]
pub fn combined(stat: Option<f64>, syst: Option<f64>, paper: &PaperValue) -> Option<f64> {
    let s = stat.filter(|v| v.is_finite())?;
    let y = syst.filter(|v| v.is_finite()).unwrap_or(0.0);
    let p = paper.uncertainty.unwrap_or(0.0);
    let c = (s * s + y * y + p * p).sqrt();
    (c > 0.0).then_some(c)
}

/// The verdict on an estimate with statistical error `stat` and systematic error
/// `syst` against the paper's value (module docs).
#[must_use]
pub fn verdict(e: &Estimate, stat: Option<f64>, syst: Option<f64>) -> Verdict {
    let not = |why: String| Verdict::NotTestable { why };
    let Some(paper) = e.paper else {
        return not("the paper gives no value".into());
    };
    let Some(v) = e.value else {
        return not(e.reason.clone().unwrap_or_else(|| "no estimate".into()));
    };
    if e.status == Status::Unreliable && e.flaws.iter().any(|f| !f.testable()) {
        return not(thin_reason(e));
    }
    let Some(c) = combined(stat, syst, &paper) else {
        return not("no uncertainty".into());
    };
    let d = (v - paper.value) / c;
    let wide = (0.25 * paper.value.abs()).max(0.1);
    if d.abs() <= 2.0 && c > wide {
        return not(format!(
            "the combined uncertainty {} (statistical {}, systematic {}) exceeds max(25% of the paper's value, 0.1) = {}: agreement within it would mean nothing",
            crate::data::text::short(c),
            stat.map_or("—".into(), crate::data::text::short),
            syst.map_or("—".into(), crate::data::text::short),
            crate::data::text::short(wide)
        ));
    }
    if d.abs() <= 2.0 {
        Verdict::Agrees { sigma: d }
    } else {
        Verdict::Disagrees { sigma: d }
    }
}

/// The flaws that make an estimate untestable, in words.
fn thin_reason(e: &Estimate) -> String {
    let words: Vec<&str> = e
        .flaws
        .iter()
        .filter(|f| !f.testable())
        .map(|f| match f {
            Flaw::ShortWindow => "the power-law range spans less than a decade",
            Flaw::NotDetermined => "the uncertainty exceeds 25% of the value",
            Flaw::EdgeOfBox => "the best collapse lies at the edge of the search range",
            Flaw::TooFewCurves => "fewer than three curves (deltas) to test the form",
            Flaw::NoError => "no error estimate",
            Flaw::Degenerate => "the data fix only a combination of two parameters",
            Flaw::PoorFit | Flaw::NoCollapse => "",
        })
        .collect();
    format!("{} at this statistics", words.join("; "))
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn est(v: f64, flaws: &[Flaw]) -> Estimate {
        let mut e = Estimate::new(EstimateId::X1, "test");
        e.set(v, 0.1);
        if !flaws.is_empty() {
            e.unreliable(flaws, "because");
        }
        e
    }

    #[test]
    fn distance_in_combined_sigma_and_untestable_thin_data() {
        // paper x1 = 3.00 ± 0.06; stat 0.08, syst 0: combined 0.1
        let v = verdict(&est(3.15, &[]), Some(0.08), Some(0.0));
        assert!(
            matches!(v, Verdict::Agrees { sigma } if (sigma - 1.5).abs() < 1e-9),
            "{v:?}"
        );
        let v = verdict(&est(2.5, &[]), Some(0.08), None);
        assert!(
            matches!(v, Verdict::Disagrees { sigma } if (sigma + 5.0).abs() < 1e-9),
            "{v:?}"
        );
        // a failed collapse is a finding; a short window is thin data
        let v = verdict(&est(2.5, &[Flaw::NoCollapse]), Some(0.08), None);
        assert!(matches!(v, Verdict::Disagrees { .. }), "{v:?}");
        let v = verdict(&est(2.5, &[Flaw::ShortWindow]), Some(0.08), None);
        assert!(matches!(v, Verdict::NotTestable { .. }), "{v:?}");
        // a systematic spread of 0.8 makes agreement meaningless, not a disagreement
        let v = verdict(&est(3.5, &[]), Some(0.08), Some(0.8));
        assert!(
            matches!(&v, Verdict::NotTestable { why } if why.contains("combined uncertainty")),
            "{v:?}"
        );
        let v = verdict(&est(6.0, &[]), Some(0.08), Some(0.8));
        assert!(matches!(v, Verdict::Disagrees { .. }), "{v:?}");
    }

    fn valued(key: Key, v: f64, inputs: &[Key]) -> Estimate {
        let mut e = Estimate::new(key, "test");
        e.set(v, 0.01);
        e.inputs = inputs.to_vec();
        e
    }

    fn measured(e: &Estimate, stat: f64) -> Measured<'_> {
        Measured {
            estimate: e,
            stat: Some(stat),
            syst: None,
        }
    }

    #[test]
    fn a_disagreement_the_sticky_control_shares_is_its_own_verdict() {
        let id = EstimateId::M_MAX_SLOPE;
        let sticky_key = Key::of_case(id, "sticky");
        let offset_key = Key::of_case(EstimateId::STICKY_OFFSET, id.name());
        let inelastic = valued(id.into(), 0.589, &[]);
        let sticky = valued(sticky_key.clone(), 0.590, &[]);
        let judged = |offset: f64, se: f64| {
            let off = valued(offset_key.clone(), offset, &[id.into(), sticky_key.clone()]);
            let all = [
                measured(&inelastic, 0.002),
                measured(&sticky, 0.002),
                measured(&off, se),
            ];
            judge(&all[0], &all).0.unwrap()
        };
        // 0.589 ± 0.002 is 39 σ from 2/3; the sticky gas reads the same within errors
        let v = judged(-0.001, 0.001);
        assert!(
            matches!(v, Verdict::DisagreesLikeSticky { sticky, .. } if (sticky - 0.590).abs() < 1e-12),
            "{v:?}"
        );
        assert!(
            v.text()
                .contains("as the sticky gas does at the same N and t")
        );
        // a difference of 5 of its errors, small beside the distance to 2/3 (0.078):
        // the sticky gas deviates 94% as far, most of it is shared
        let v = judged(-0.005, 0.001);
        assert!(
            matches!(v, Verdict::DisagreesMostlyLikeSticky { share, .. } if (share - 0.9356).abs() < 1e-3),
            "{v:?}"
        );
        assert!(
            v.text().contains("deviates the same way, 94% as far"),
            "{}",
            v.text()
        );
        // a difference of more than half the distance: a plain disagreement, either way
        for offset in [-0.05, 0.05] {
            let v = judged(offset, 0.001);
            assert!(matches!(v, Verdict::Disagrees { .. }), "{offset}: {v:?}");
        }
        // without a sticky control nothing changes
        let all = [measured(&inelastic, 0.002)];
        assert!(matches!(
            judge(&all[0], &all).0,
            Some(Verdict::Disagrees { .. })
        ));
    }

    #[test]
    fn an_agreement_whose_best_collapse_fails_says_both() {
        let id = EstimateId::X2_OVER_X1;
        let estimate = valued(id.into(), 0.8992, &[]);
        let s_key = Key::of_case(
            EstimateId::FREE_COLLAPSE_S,
            EstimateId::PAPER_X2_OVER_X1.name(),
        );
        let text = |s: f64, se: f64| {
            let free = valued(s_key.clone(), s, &[]);
            let all = [measured(&estimate, 0.0205), measured(&free, se)];
            let (v, q) = judge(&all[0], &all);
            verdict_text(&v.unwrap(), &q)
        };
        let t = text(7.5, 0.4);
        assert!(t.starts_with("agrees"), "{t}");
        assert!(
            t.contains(
                "but the best collapse fails (S = 7.50 ± 0.40 at its free minimum): the form itself does not hold"
            ),
            "{t}"
        );
        // S = 2.5 ± 0.4 is not above 2 by twice its error: no qualifier
        assert_eq!(text(2.5, 0.4), "agrees (0.9 σ)");
        // a collapse made on one case names it
        let mut free = valued(s_key.clone(), 7.5, &[]);
        free.parts.push(crate::estimate::Part::new(
            Some("delta_0.008"),
            None,
            7.5,
            0.4,
        ));
        let all = [measured(&estimate, 0.0205), measured(&free, 0.4)];
        let (v, q) = judge(&all[0], &all);
        let t = verdict_text(&v.unwrap(), &q);
        assert!(
            t.contains("(S = 7.50 ± 0.40 at its free minimum on delta_0.008)"),
            "{t}"
        );
    }
}
