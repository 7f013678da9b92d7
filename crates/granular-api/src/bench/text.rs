//! Numbers as the bench's tables print them: a rate the clock did not resolve is
//! `<res`, never a NaN; core-hours to two significant digits; the spread of repeats.

/// `x` with `digits` decimals, or `<res` where the clock did not resolve it.
#[must_use]
pub fn fixed(x: Option<f64>, digits: usize) -> String {
    x.map_or_else(|| "<res".to_string(), |v| format!("{v:.digits$}"))
}

/// The range of `values` as text, `" (repeats a-b)"`, or nothing for fewer than two.
#[must_use]
pub fn spread(values: &[f64]) -> String {
    if values.len() < 2 {
        return String::new();
    }
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    format!(" (repeats {lo:.2}-{hi:.2}x)")
}

/// Core-hours as text: whole hours from 10 on, two significant digits below.
#[must_use]
pub fn hours(h: f64) -> String {
    if h >= 10.0 {
        format!("{h:.0}")
    } else {
        let digits = if h > 0.0 {
            (1.0 - h.log10().floor()).max(0.0) as usize
        } else {
            0
        };
        format!("{h:.digits$}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hours_keep_two_digits() {
        assert_eq!(hours(845.4), "845");
        assert_eq!(hours(12.6), "13");
        assert_eq!(hours(9.87), "9.9");
        assert_eq!(hours(0.166), "0.17");
        assert_eq!(hours(0.0123), "0.012");
        assert_eq!(hours(0.0), "0");
    }

    #[test]
    fn spread_of_repeats() {
        assert_eq!(spread(&[1.5]), "");
        assert_eq!(spread(&[1.5, 1.25, 1.75]), " (repeats 1.25-1.75x)");
    }

    #[test]
    fn an_unresolved_rate_is_said_so() {
        assert_eq!(fixed(None, 2), "<res");
        assert_eq!(fixed(Some(1.234), 2), "1.23");
    }
}
