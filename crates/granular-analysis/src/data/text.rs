//! Numbers as text: [`short`] in reports, reasons, legends and labels, [`key_number`]
//! in the names of case families (`soft_chi_0.2`).
//!
//! ```
//! use granular_analysis::data::text::{key_number, short};
//! assert_eq!(short(2.718281828), "2.7183");
//! assert_eq!(short(16384.0), "16384");
//! assert_eq!(short(1.5e-5), "1.500e-5");
//! assert_eq!(key_number(0.2 + 3e-12), "0.2");
//! ```

/// Compact number formatting for reports: four decimals without trailing zeros below
/// 100, integers from 100, scientific notation outside `[1e-3, 1e5)`.
#[must_use]
pub fn short(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e5).contains(&a) {
        format!("{v:.3e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// A law parameter in a family's name: rounded to nine decimals, so that a few ulps
/// of rounding in a derived exponent do not split a family.
#[must_use]
pub fn key_number(v: f64) -> String {
    let r = (v * 1e9).round() / 1e9;
    format!("{r}")
}
