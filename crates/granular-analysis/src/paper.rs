//! The paper's values (Shinde, Das & Rajesh, section III), for the comparison column
//! of the report only: no estimate, fit range or figure is computed from them.

use serde::Serialize;

/// A value quoted by the paper (or a law it quotes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PaperValue {
    /// The value.
    pub value: f64,
    /// Its quoted uncertainty, if any.
    pub uncertainty: Option<f64>,
    /// Where it comes from.
    pub source: &'static str,
}

const fn pv(value: f64, uncertainty: Option<f64>, source: &'static str) -> Option<PaperValue> {
    Some(PaperValue {
        value,
        uncertainty,
        source,
    })
}

/// The paper's value for an estimate id (see [`crate::estimate`] for the ids).
#[must_use]
pub fn paper_value(id: &str) -> Option<PaperValue> {
    match id {
        "x1" => pv(3.00, Some(0.06), "eq. (5a), collapse of Fig. 2a"),
        "x1_slope" => pv(3.00, Some(0.06), "eq. (5a)"),
        "x2" => pv(2.66, Some(0.08), "eq. (5b), collapse of Fig. 2b"),
        "x2_over_x1" => pv(0.88, None, "Fig. 2b scaling t m^-0.88"),
        "uc2_slope" => pv(-2.0 / 3.0, None, "Fig. 3, line of slope -2/3"),
        "sigma_max_slope" => pv(-1.22, None, "Fig. 4, 2 x2/3 - x1"),
        "m_max_slope" => pv(2.0 / 3.0, None, "sticky-gas law M_max ~ t^(2/3)"),
        "eta" => pv(0.5, None, "Fig. 6 inset"),
        "tau" => pv(1.75, Some(0.08), "Fig. 9a, f4(z) ~ z^-tau"),
        "alpha" => pv(1.56, None, "eq. (9), 1 + x1/(2 x2)"),
        "small_m_exponent" => pv(3.00 / 2.66, None, "eq. (8), m / t^(x1/x2)"),
        "beta" => pv(0.37, None, "eq. (11), 1/x2"),
        "delta_size_exponent" => pv(2.0 / 2.66, None, "eq. (10), m / delta^(2/x2)"),
        "large_m_amplitude" => pv(4.0 / 3.0, None, "eq. (7), sticky-gas t^(-4/3)"),
        "large_m_exponent" => pv(2.0 / 3.0, None, "eq. (7), sticky-gas m / t^(2/3)"),
        "t1_delta_exponent" => pv(-0.66, None, "t1 ~ delta^(-2/x1), section III"),
        "energy_slope" => pv(-2.0 / 3.0, None, "E ~ t^(-2/3), section III"),
        _ => None,
    }
}
