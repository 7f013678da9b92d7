//! Consistency relations of the paper, as differences of the program's own estimates
//! that should vanish (`check_*`).
//!
//! Every relation takes the measured exponents. Where the paper's derivation also
//! puts in a sticky-gas law, the law is measured too: `sigma_max ~ M_max^x2 t^-x1`
//! takes the measured `M_max ~ t^mu` (`m_max_slope`), and `alpha = a - b/2 + x1/(2 x2)`
//! (matching `f4`'s large-z `z^(-1/2)` to `f3`'s small-z one with `N = t^-a f3(m/t^b)`)
//! takes the large-m collapse's measured `a` and `b`. The forms with the paper's
//! `mu = 2/3` and `a - b/2 = 1` stay beside them as `check_sigma_max_paper_form` and
//! `check_alpha_paper_form`; `beta = 1/x2` and `t1 ~ delta^(-2/x1)` are also checked
//! with the paper's `x2 = 2.66` and `x1 = 3.00` in place of the measured ones
//! (`check_beta_paper_x2`, `check_t1_paper_x1`), so that a failed check says whether
//! the relation or the measured exponent is at odds.

use super::claims::Claim;
use super::id::EstimateId as I;
use super::id::{Declaration, EstimateId, paper};
use super::pass::{Pass, derived};
use super::sigma::x1_used;
use super::types::Kind;

/// The estimates of this family, each declared once.
impl EstimateId {
    /// `alpha - (a - b/2 + x1/(2 x2))` with the large-m collapse's `a`, `b`.
    pub const CHECK_ALPHA: EstimateId = EstimateId::declare(&Declaration {
        name: "check_alpha",
        symbol: "check_alpha",
        relation: "alpha - (a - b/2 + x1/(2 x2)) = 0, a and b of the large-m collapse (the paper: a - b/2 = 1)",
        kind: Kind::Check,
        paper: paper(0.0, None, "eq. (9)"),
        form: None,
    });
    /// `alpha - (1 + x1/(2 x2))`: the paper's form, with the sticky `a = 4/3`, `b = 2/3`.
    pub const CHECK_ALPHA_PAPER_FORM: EstimateId = EstimateId::declare(&Declaration {
        name: "check_alpha_paper_form",
        symbol: "check_alpha_paper_form",
        relation: "alpha - (1 + x1/(2 x2)) = 0 (the sticky gas's a = 4/3, b = 2/3 assumed)",
        kind: Kind::Check,
        paper: paper(0.0, None, "eq. (9)"),
        form: None,
    });
    /// `beta - 1/x2`.
    pub const CHECK_BETA: EstimateId = EstimateId::declare(&Declaration {
        name: "check_beta",
        symbol: "check_beta",
        relation: "beta - 1/x2 = 0",
        kind: Kind::Check,
        paper: paper(0.0, None, "eq. (11)"),
        form: None,
    });
    /// `beta - 1/x2` with the paper's `x2 = 2.66`.
    pub const CHECK_BETA_PAPER_X2: EstimateId = EstimateId::declare(&Declaration {
        name: "check_beta_paper_x2",
        symbol: "check_beta_paper_x2",
        relation: "beta - 1/x2 = 0 with the paper's x2 = 2.66 in place of the measured one",
        kind: Kind::Check,
        paper: paper(0.0, None, "eq. (11)"),
        form: None,
    });
    /// `sigma_max` slope `- (x2 mu - x1)` with the measured `M_max ~ t^mu`.
    pub const CHECK_SIGMA_MAX: EstimateId = EstimateId::declare(&Declaration {
        name: "check_sigma_max",
        symbol: "check_sigma_max",
        relation: "sigma_max slope - (x2 mu - x1) = 0, mu the measured M_max exponent (the paper: mu = 2/3)",
        kind: Kind::Check,
        paper: paper(0.0, None, "section III, sigma_max ~ M_max^x2 t^-x1"),
        form: None,
    });
    /// `sigma_max` slope `- (2 x2/3 - x1)`: the paper's form, `M_max ~ t^(2/3)` assumed.
    pub const CHECK_SIGMA_MAX_PAPER_FORM: EstimateId = EstimateId::declare(&Declaration {
        name: "check_sigma_max_paper_form",
        symbol: "check_sigma_max_paper_form",
        relation: "sigma_max slope - (2 x2/3 - x1) = 0 (M_max ~ t^(2/3) assumed)",
        kind: Kind::Check,
        paper: paper(0.0, None, "section III, sigma_max ~ t^(2 x2/3 - x1)"),
        form: None,
    });
    /// Free small-m size exponent `- x1/x2`.
    pub const CHECK_SMALL_M_EXPONENT: EstimateId = EstimateId::declare(&Declaration {
        name: "check_small_m_exponent",
        symbol: "check_small_m_exponent",
        relation: "b (small-m collapse) - x1/x2 = 0",
        kind: Kind::Check,
        paper: None,
        form: None,
    });
    /// Free delta size exponent `- 2/x2`.
    pub const CHECK_DELTA_SIZE_EXPONENT: EstimateId = EstimateId::declare(&Declaration {
        name: "check_delta_size_exponent",
        symbol: "check_delta_size_exponent",
        relation: "b' (delta collapse) - 2/x2 = 0",
        kind: Kind::Check,
        paper: None,
        form: None,
    });
    /// `a - 2 b` of the large-m collapse.
    pub const CHECK_LARGE_M: EstimateId = EstimateId::declare(&Declaration {
        name: "check_large_m",
        symbol: "check_large_m",
        relation: "a - 2 b (large-m collapse; mass conservation) = 0",
        kind: Kind::Check,
        paper: None,
        form: None,
    });
    /// `t1` delta exponent `+ 2/x1`.
    pub const CHECK_T1: EstimateId = EstimateId::declare(&Declaration {
        name: "check_t1",
        symbol: "check_t1",
        relation: "t1 delta exponent - (-2/x1) = 0",
        kind: Kind::Check,
        paper: paper(0.0, None, "section III, t1 ~ delta^(-2/x1)"),
        form: None,
    });
    /// `t1` delta exponent `+ 2/x1` with the paper's `x1 = 3.00`.
    pub const CHECK_T1_PAPER_X1: EstimateId = EstimateId::declare(&Declaration {
        name: "check_t1_paper_x1",
        symbol: "check_t1_paper_x1",
        relation: "t1 delta exponent - (-2/x1) = 0 with the paper's x1 = 3.00 in place of the measured one",
        kind: Kind::Check,
        paper: paper(0.0, None, "section III, t1 ~ delta^(-2/x1)"),
        form: None,
    });
    /// `x1` (slope) `- x1` (collapse).
    pub const CHECK_X1_SLOPE: EstimateId = EstimateId::declare(&Declaration {
        name: "check_x1_slope",
        symbol: "check_x1_slope",
        relation: "x1 (slope) - x1 (collapse) = 0",
        kind: Kind::Check,
        paper: None,
        form: None,
    });
}

/// The estimates of this family, in report order.
pub(crate) const ESTIMATES: [EstimateId; 12] = [
    EstimateId::CHECK_ALPHA,
    EstimateId::CHECK_ALPHA_PAPER_FORM,
    EstimateId::CHECK_BETA,
    EstimateId::CHECK_BETA_PAPER_X2,
    EstimateId::CHECK_SIGMA_MAX,
    EstimateId::CHECK_SIGMA_MAX_PAPER_FORM,
    EstimateId::CHECK_SMALL_M_EXPONENT,
    EstimateId::CHECK_DELTA_SIZE_EXPONENT,
    EstimateId::CHECK_LARGE_M,
    EstimateId::CHECK_T1,
    EstimateId::CHECK_T1_PAPER_X1,
    EstimateId::CHECK_X1_SLOPE,
];

/// One relation: its id, its inputs and the difference.
struct Relation {
    id: I,
    inputs: [Option<I>; 4],
    f: fn(&[f64]) -> f64,
}

/// The paper's claims this family tests.
pub(crate) const CLAIMS: [Claim; 4] = [
    Claim {
        statement: "alpha = 1 + x1/(2 x2) with the x1, x2 of sigma (and the measured large-m a, b for the paper's 1 = a - b/2)",
        figure: "eq. 9",
        estimate: I::CHECK_ALPHA,
        test: None,
    },
    Claim {
        statement: "beta = 1/x2 with the x2 of sigma",
        figure: "eq. 11",
        estimate: I::CHECK_BETA,
        test: None,
    },
    Claim {
        statement: "the sigma_max exponent is 2 x2/3 - x1 (sigma_max ~ M_max^x2 t^-x1, with the measured M_max ~ t^mu for the paper's 2/3)",
        figure: "Fig. 4",
        estimate: I::CHECK_SIGMA_MAX,
        test: None,
    },
    Claim {
        statement: "the t1 exponent is -2/x1 with the x1 of sigma",
        figure: "section III",
        estimate: I::CHECK_T1,
        test: None,
    },
];

/// The consistency relations.
pub(crate) fn estimate(a: &mut Pass<'_>) {
    let x1 = x1_used(a);
    for r in relations(x1) {
        let inputs: Vec<_> = r
            .inputs
            .iter()
            .flatten()
            .filter_map(|i| a.get(*i).cloned())
            .collect();
        let refs: Vec<_> = inputs.iter().collect();
        if refs.len() < r.inputs.iter().flatten().count() {
            let mut e = super::types::Estimate::new(r.id, "difference of own estimates");
            e.insufficient("an input estimate was not made");
            a.push(e, super::selection::Rule::Nothing);
            continue;
        }
        let (mut e, rule) = derived(r.id, &refs, r.f, "difference of own estimates");
        e.kind = Kind::Check;
        e.relation = Some(r.id.relation().to_string());
        a.push(e, rule);
    }
}

/// The relations, with `x1` the estimate the derived quantities use.
fn relations(x1: I) -> [Relation; 12] {
    [
        Relation {
            id: I::CHECK_ALPHA,
            inputs: [
                Some(I::ALPHA),
                Some(I::X2_OVER_X1),
                Some(I::LARGE_M_AMPLITUDE),
                Some(I::LARGE_M_EXPONENT),
            ],
            f: |v| v[0] - (v[2] - v[3] / 2.0 + 1.0 / (2.0 * v[1])),
        },
        Relation {
            id: I::CHECK_ALPHA_PAPER_FORM,
            inputs: [Some(I::ALPHA), Some(I::X2_OVER_X1), None, None],
            f: |v| v[0] - (1.0 + 1.0 / (2.0 * v[1])),
        },
        Relation {
            id: I::CHECK_BETA,
            inputs: [Some(I::BETA), Some(I::X2), None, None],
            f: |v| v[0] - 1.0 / v[1],
        },
        Relation {
            id: I::CHECK_BETA_PAPER_X2,
            inputs: [Some(I::BETA), None, None, None],
            f: |v| v[0] - 1.0 / paper_value(I::X2),
        },
        Relation {
            id: I::CHECK_SIGMA_MAX,
            inputs: [
                Some(I::SIGMA_MAX_SLOPE),
                Some(x1),
                Some(I::X2),
                Some(I::M_MAX_SLOPE),
            ],
            f: |v| v[0] - (v[2] * v[3] - v[1]),
        },
        Relation {
            id: I::CHECK_SIGMA_MAX_PAPER_FORM,
            inputs: [Some(I::SIGMA_MAX_SLOPE), Some(x1), Some(I::X2), None],
            f: |v| v[0] - (2.0 * v[2] / 3.0 - v[1]),
        },
        Relation {
            id: I::CHECK_SMALL_M_EXPONENT,
            inputs: [Some(I::SMALL_M_EXPONENT), Some(I::X2_OVER_X1), None, None],
            f: |v| v[0] - 1.0 / v[1],
        },
        Relation {
            id: I::CHECK_DELTA_SIZE_EXPONENT,
            inputs: [Some(I::DELTA_SIZE_EXPONENT), Some(I::X2), None, None],
            f: |v| v[0] - 2.0 / v[1],
        },
        Relation {
            id: I::CHECK_LARGE_M,
            inputs: [
                Some(I::LARGE_M_AMPLITUDE),
                Some(I::LARGE_M_EXPONENT),
                None,
                None,
            ],
            f: |v| v[0] - 2.0 * v[1],
        },
        Relation {
            id: I::CHECK_T1,
            inputs: [Some(I::T1_DELTA_EXPONENT), Some(x1), None, None],
            f: |v| v[0] + 2.0 / v[1],
        },
        Relation {
            id: I::CHECK_T1_PAPER_X1,
            inputs: [Some(I::T1_DELTA_EXPONENT), None, None, None],
            f: |v| v[0] + 2.0 / paper_value(I::X1),
        },
        Relation {
            id: I::CHECK_X1_SLOPE,
            inputs: [Some(I::X1_SLOPE), Some(I::X1), None, None],
            f: |v| v[0] - v[1],
        },
    ]
}

/// The paper's value of an exponent, from its declaration (NaN without one).
fn paper_value(id: I) -> f64 {
    id.paper().map_or(f64::NAN, |p| p.value)
}
