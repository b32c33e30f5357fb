//! The landing gear: a small list of vertical spring–damper units between
//! the landing beam and the deck, and their contact law (docs/model.md §4,
//! docs/model.md "Gear units").
//!
//! Unit u sits at x̄_u on the landing beam and rests on the deck at
//! X_u(t) = X_C(t) + x̄_u. It couples the modal state x = [q; Q] through its
//! row g_u(t) = [ψ(x̄_u); −Φ(X_u(t))]: its extension from free length is
//! e_u = g_u·x − s_u (s_u = l_K,u − (Z_0 − h/2), the initial compression
//! with the aircraft level) and its force F_u = K_u e_u + C_u ė_u, negative
//! in compression (D7). It acts as −F_u ψ(x̄_u) on the landing beam and
//! +F_u Φ(X_u) on the floating beam, i.e. as the modal load −F_u g_u.
//!
//! One unit at the centre (the paper) is the list of one.

use crate::config::Footprint;
use crate::config::{Config, GearContact};
use crate::structure::beam_modes::BeamModes;
use crate::structure::floating::Floating;
use nalgebra::DVector;

/// One unit, resolved for the solver.
#[derive(Debug, Clone)]
pub struct Unit {
    /// Its name.
    pub name: String,
    /// x̄ along the landing beam from its centre (m).
    pub position: f64,
    /// Spring K (N/m per unit width).
    pub spring: f64,
    /// Damper C (N s/m per unit width).
    pub damper: f64,
    /// Free length l_K (m).
    pub free_length: f64,
    /// s = l_K − (Z_0 − h/2): compression at zero modal displacement (m);
    /// the preload of an attached unit is K s.
    pub precompression: f64,
    /// Y offset from the fuselage axis (m); 0 in 2-D.
    pub lateral: f64,
    /// The tyres' contact rectangle on a plate; None: a point.
    pub footprint: Option<Footprint>,
    /// Landing-beam mode values at x̄, ψ(x̄), and on a rolling aircraft
    /// the roll's lever, the lateral offset (m per rad).
    pub psi: DVector<f64>,
}

/// The gear units and their contact law.
#[derive(Debug, Clone)]
pub struct Gear {
    /// The units, in configuration order.
    pub units: Vec<Unit>,
    /// Whether a unit may pull (attached) or only push (unilateral).
    pub contact: GearContact,
    /// Half the deck's length (m): beyond it a unit has no deck under it.
    pub deck_half: f64,
    /// The fuselage axis's Y on a plate's deck (m): touchdown.y.
    pub axis_y: f64,
}

/// Most contact-set iterations in one step before the step is refused. A
/// consistent set is normally found in one or two; each iteration flips
/// only inconsistent units, so a cycle means the step cannot be resolved.
pub const MAX_CONTACT_ITERATIONS: usize = 32;

impl Gear {
    /// The units of a validated configuration, with the landing modes
    /// and, if the aircraft `rolls`, the roll coordinate after them.
    pub fn new(c: &Config, landing: &BeamModes, rolls: bool) -> Gear {
        let gap0 = c.touchdown.z - 0.5 * c.deck_thickness();
        let nb = landing.len();
        let units = c
            .gear
            .units()
            .into_iter()
            .map(|u| Unit {
                psi: DVector::from_fn(nb + usize::from(rolls), |i, _| {
                    if i < nb {
                        landing.value(i, u.position)
                    } else {
                        u.lateral
                    }
                }),
                lateral: u.lateral,
                footprint: u.footprint,
                name: u.name,
                position: u.position,
                spring: u.stiffness,
                damper: u.damping,
                free_length: u.free_length,
                precompression: u.free_length - gap0,
            })
            .collect();
        Gear {
            units,
            contact: c.gear_contact,
            deck_half: 0.5 * c.deck_length(),
            axis_y: c.touchdown.y,
        }
    }

    /// Number of units.
    pub fn len(&self) -> usize {
        self.units.len()
    }

    /// Whether there are none (never, for a validated configuration).
    pub fn is_empty(&self) -> bool {
        self.units.is_empty()
    }

    /// Unit `u`'s row g_u = [ψ(x̄_u); −Φ(X_C + x̄_u)] into `g` (length
    /// M_l + M_f). Past the deck's ends (a take-off's climb-out) there is no
    /// deck under the unit: Φ's part is 0, and the unit measures its height
    /// from the deck's calm level. On a plate Φ is taken at the unit's
    /// (X, Y), or averaged over its footprint (the part of it on the deck,
    /// over the whole footprint's area: a uniform pressure).
    pub fn row(&self, u: usize, floating: &Floating, x_contact: f64, g: &mut [f64]) {
        let unit = &self.units[u];
        let nl = unit.psi.len();
        g[..nl].copy_from_slice(unit.psi.as_slice());
        let x = x_contact + unit.position;
        if !self.over_deck(x) {
            g[nl..].fill(0.0);
            return;
        }
        let deck = &mut g[nl..];
        match floating {
            Floating::Beam(b) => {
                for (k, gk) in deck.iter_mut().enumerate() {
                    *gk = -b.value(k, x);
                }
            }
            Floating::Plate(p) => {
                let y = self.axis_y + unit.lateral;
                match unit.footprint {
                    None => p.values_into(x, y, deck),
                    Some(f) => {
                        let (a, b) = p.half_sizes();
                        let (x0, x1) = (x - 0.5 * f.length, x + 0.5 * f.length);
                        let (y0, y1) = (y - 0.5 * f.width, y + 0.5 * f.width);
                        let (cx0, cx1) = (x0.max(-a), x1.min(a));
                        let (cy0, cy1) = (y0.max(-b), y1.min(b));
                        p.means_into(cx0, cx1, cy0, cy1, deck);
                        let on = (cx1 - cx0) * (cy1 - cy0) / (f.length * f.width);
                        deck.iter_mut().for_each(|v| *v *= on);
                    }
                }
                deck.iter_mut().for_each(|v| *v = -*v);
            }
        }
    }

    /// Whether the deck lies under X (m).
    pub fn over_deck(&self, x: f64) -> bool {
        x.abs() <= self.deck_half
    }

    /// Whether a unit with extension `e` (m) and would-be force
    /// `force` = K e + C ė (N) starts to act: always when attached; when
    /// unilateral, once it reaches the deck (e ≤ 0) pushing (F < 0, D7 signs).
    pub fn acts(&self, e: f64, force: f64) -> bool {
        match self.contact {
            GearContact::Attached => true,
            GearContact::Unilateral => e <= 0.0 && force < 0.0,
        }
    }

    /// Whether a step's solution is consistent for a unit that `acting`
    /// (or not) has extension `e` and force (would-be force) `force`:
    /// an acting unit must push (F < 0); a free one must not have reached
    /// the deck pushing (not e ≤ 0 with F < 0). An acting unit may end a
    /// step slightly above its free length while its damper still pushes
    /// (it touched within the step): requiring e ≤ 0 of it too would leave
    /// no consistent state for a damped unit touching down, since the
    /// damper's force jumps from 0 to C ė at e = 0.
    pub fn consistent(&self, acting: bool, e: f64, force: f64) -> bool {
        match self.contact {
            GearContact::Attached => true,
            GearContact::Unilateral if acting => force < 0.0,
            GearContact::Unilateral => !(e <= 0.0 && force < 0.0),
        }
    }
}

/// Solves `a w = b` in place for a small dense system (row-major `n × n`,
/// partial pivoting); `false` when singular. The gear's contact sets are a
/// handful of units, so this beats a general solver and allocates nothing.
pub fn solve_small(a: &mut [f64], b: &mut [f64], n: usize) -> bool {
    for col in 0..n {
        let mut piv = col;
        for r in col + 1..n {
            if a[r * n + col].abs() > a[piv * n + col].abs() {
                piv = r;
            }
        }
        if a[piv * n + col] == 0.0 || !a[piv * n + col].is_finite() {
            return false;
        }
        if piv != col {
            for k in 0..n {
                a.swap(col * n + k, piv * n + k);
            }
            b.swap(col, piv);
        }
        let d = a[col * n + col];
        for r in col + 1..n {
            let f = a[r * n + col] / d;
            if f != 0.0 {
                for k in col..n {
                    a[r * n + k] -= f * a[col * n + k];
                }
                b[r] -= f * b[col];
            }
        }
    }
    for col in (0..n).rev() {
        let mut acc = b[col];
        for k in col + 1..n {
            acc -= a[col * n + k] * b[k];
        }
        b[col] = acc / a[col * n + col];
    }
    true
}
