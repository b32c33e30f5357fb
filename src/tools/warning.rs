//! A warning of `check`, and how its numbers print.

use serde::Serialize;
use std::fmt;

/// Something a valid configuration implies that is probably not meant, and
/// the fields to change.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Warning {
    /// What it is, e.g. `element_ratio`, `nyquist_landing`.
    pub kind: &'static str,
    /// The configuration fields that set it.
    pub fields: Vec<&'static str>,
    /// What it is, what it does to the results, and what to change.
    pub message: String,
}

impl fmt::Display for Warning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (fields: {})", self.message, self.fields.join(", "))
    }
}

/// A length without float noise (6 significant digits).
pub(crate) fn fmt_len(x: f64) -> String {
    sig(x, 6)
}

/// `x` rounded to `digits` significant digits, shortest form.
pub(crate) fn sig(x: f64, digits: usize) -> String {
    let s = format!("{x:.*e}", digits.saturating_sub(1));
    let v: f64 = s.parse().unwrap_or(x);
    format!("{v}")
}

/// e^x as a reader takes it in: three figures, in powers of ten beyond a
/// million, as e^x itself beyond what a float holds.
pub(crate) fn growth_factor(x: f64) -> String {
    let f = x.exp();
    if f < 1e6 {
        sig(f, 3)
    } else if f.is_finite() {
        format!("{f:.3e}")
    } else {
        format!("e^{}", sig(x, 4))
    }
}
