//! Times as every tool prints them: from the step number, step × Δt, to
//! Δt's decimals (`8.495`, not `8.495000000000001`).

/// Decimal places of Δt as written (its shortest round-trip form):
/// 0.005 → 3, 0.0025 → 4, 1 → 0.
pub fn step_decimals(dt: f64) -> usize {
    let s = dt.to_string();
    s.split_once('.').map_or(0, |(_, frac)| frac.len())
}

/// The time of step `step`, step × Δt, to Δt's precision: `8.495`, never
/// `8.495000000000001`.
pub fn time_text(step: u64, dt: f64) -> String {
    format!("{:.*}", step_decimals(dt), step as f64 * dt)
}

/// A time `t` (s) of a run with step Δt, printed as [`time_text`] of the
/// nearest step.
pub fn time_of(t: f64, dt: f64) -> String {
    if dt > 0.0 && t.is_finite() && t >= 0.0 {
        time_text((t / dt).round() as u64, dt)
    } else {
        t.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    /// Times from the step number to Δt's decimals: 1699 × 0.005 is
    /// 8.495000000000001 in floating point, printed 8.495.
    #[test]
    fn times_print_to_the_steps_precision() {
        assert_eq!(1699.0 * 0.005, 8.495000000000001);
        assert_eq!(time_text(1699, 0.005), "8.495");
        assert_eq!(time_text(505, 0.005), "2.525");
        assert_eq!(time_text(0, 0.005), "0.000");
        assert_eq!(time_text(3, 0.0025), "0.0075");
        assert_eq!(time_text(7, 1.0), "7");
        assert_eq!(step_decimals(1e-5), 5);
        assert_eq!(time_of(2.5250000000000004, 0.005), "2.525");
    }
}
