//! How figures are written in the reports: a value and its error with digits
//! that suit the error, and axis numbers without trailing zeros.

use crate::tally::Estimate;

/// "m ± s" with digits that suit the error.
pub fn pm(m: f64, s: f64) -> String {
    if !m.is_finite() {
        return "–".into();
    }
    if !(s.is_finite() && s > 0.0) {
        return format!("{m:.5}");
    }
    let d = (-(s.log10().floor()) + 1.0).clamp(0.0, 8.0) as usize;
    format!("{m:.d$} ± {s:.d$}")
}

pub(crate) fn est(e: Estimate) -> String {
    pm(e.mean, e.std_err)
}

pub fn num(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.2e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.2}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    } else {
        format!("{v:.4}")
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    }
}
