//! The prescribed horizontal motion of the aircraft (paper eq. 9,
//! docs/model.md §2, D10): constant deceleration until it stops, then parked.

/// Horizontal motion of the gear's contact point X_C(t) on the deck.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rollout {
    /// Touchdown position X_0 (m, floating-beam frame).
    pub x0: f64,
    /// Touchdown speed V_X0 (m/s).
    pub v0: f64,
    /// Constant acceleration a_X (m/s²), negative to brake.
    pub a: f64,
}

impl Rollout {
    /// The roll-out of a configuration's touchdown.
    pub fn of(c: &crate::config::Config) -> Rollout {
        Rollout {
            x0: c.touchdown.x,
            v0: c.touchdown.vx,
            a: c.touchdown.ax,
        }
    }

    /// Time at which V_X reaches zero and the aircraft parks (s); `None` if
    /// it never does (a_X = 0 with V_X0 ≠ 0, or a_X pushing the same way).
    /// A run that touches down at rest (V_X0 = 0) is parked from t = 0.
    pub fn stop_time(&self) -> Option<f64> {
        if self.v0 == 0.0 {
            return Some(0.0);
        }
        if self.a == 0.0 || self.a.signum() == self.v0.signum() {
            return None;
        }
        Some(-self.v0 / self.a)
    }

    /// Contact position X_C(t) (m).
    pub fn position(&self, t: f64) -> f64 {
        let t = self.stop_time().map_or(t, |ts| t.min(ts));
        self.x0 + self.v0 * t + 0.5 * self.a * t * t
    }

    /// Contact speed V_X(t) (m/s).
    pub fn velocity(&self, t: f64) -> f64 {
        match self.stop_time() {
            Some(ts) if t >= ts => 0.0,
            _ => self.v0 + self.a * t,
        }
    }

    /// Smallest and largest X_C over [0, t_end] (m).
    pub fn range(&self, t_end: f64) -> (f64, f64) {
        // X_C is monotone on [0, min(t_end, t_stop)] and constant after.
        let (a, b) = (self.position(0.0), self.position(t_end));
        (a.min(b), a.max(b))
    }
}
