//! The two beams in their dry modes and the gear between them (paper
//! eq. 20–30, docs/model.md §4); or the landing beam over a floating plate
//! (docs/model.md §3b), the aircraft with a rigid roll where it has a roll
//! inertia.
//!
//! Modal state x = [q; Q]: M_l landing-beam then M_f floating-beam
//! coordinates (m); on a plate, q ends with the roll angle θ_x (rad) when
//! the aircraft rolls. Each gear unit u couples them through its row
//! g_u(t) = [ψ(x̄_u), −Φ(X_C(t) + x̄_u)] ([`crate::structure::gear`]): while it acts its
//! spring and damper add K_u g_u g_uᵀ and C_u g_u g_uᵀ, the only parts of the
//! structural matrices that change with time.

use crate::config::Config;
use crate::structure::beam_modes::BeamModes;
use crate::structure::floating::Floating;
use crate::structure::gear::Gear;
use crate::structure::plate_modes::PlateModes;
use nalgebra::{DMatrix, DVector};

/// Modal model of the landing beam, floating beam and gear.
#[derive(Debug, Clone)]
pub struct Structure {
    /// Landing-beam dry modes ψ (x̄ from its centre).
    pub landing: BeamModes,
    /// The platform's dry modes Φ (from its centre).
    pub floating: Floating,
    /// M_l: the landing beam's modes and, on a plate, its roll.
    n_landing: usize,
    /// Diagonal of M̃ = diag(m_l l/4 I, m_f L/4 I) (kg·m); on a plate
    /// diag(m_l l/4 I, I_x, m_p ab/4 I) (kg m², the roll's I_x).
    pub mass: DVector<f64>,
    /// Diagonal of the constant stiffness: K^(l), K^(f) + K_d (N/m · m).
    pub stiffness: DVector<f64>,
    /// Hydrostatic stiffness K_d = ρ g L/4 per floating mode (N); a
    /// plate's ρ g ab/4 (N m).
    pub hydrostatic: f64,
    /// The gear units and their contact law.
    pub gear: Gear,
    /// Constant modal loads on the landing beam: its gravity (the units'
    /// preloads K s g are added per step, with their rows).
    pub constant_load_landing: DVector<f64>,
    /// Floating-beam part of the constant loads (F_g^(f) + F̄_d).
    pub constant_load_floating: DVector<f64>,
}

impl Structure {
    /// Build from a validated configuration.
    pub fn new(c: &Config) -> Structure {
        if c.is_plate() {
            return Structure::on_plate(c);
        }
        let lb = &c.landing_beam;
        let fb = &c.floating_beam;
        let landing = landing_modes(c);
        let floating = BeamModes::new(
            fb.length,
            fb.bending_stiffness,
            fb.mass_per_length,
            fb.modes,
        );
        let (nl, nf) = (lb.modes, fb.modes);
        let ml = lb.mass_per_length * lb.length / 4.0;
        let mf = fb.mass_per_length * fb.length / 4.0;
        let hydrostatic = c.water.density * c.gravity * fb.length / 4.0;
        let mass = DVector::from_fn(nl + nf, |i, _| if i < nl { ml } else { mf });
        let stiffness = DVector::from_fn(nl + nf, |i, _| {
            if i < nl {
                ml * landing.omega()[i].powi(2)
            } else {
                mf * floating.omega()[i - nl].powi(2) + hydrostatic
            }
        });
        let mut constant_load_landing = DVector::zeros(nl);
        // F_g^(l) = −m_l g ∫ψᵀ = −(m_l g l/2) e_1 (no coordinates without
        // an aircraft).
        if nl > 0 {
            constant_load_landing[0] = -lb.mass_per_length * c.gravity * lb.length / 2.0;
        }
        let mut constant_load_floating = DVector::zeros(nf);
        // F_g^(f) + F̄_d = (ρ d − m_f) g L/2 e_1: zero at floating equilibrium.
        constant_load_floating[0] =
            (c.water.density * fb.draft - fb.mass_per_length) * c.gravity * fb.length / 2.0;
        let gear = Gear::new(c, &landing, false);
        Structure {
            landing,
            floating: Floating::Beam(floating),
            n_landing: nl,
            mass,
            stiffness,
            hydrostatic,
            gear,
            constant_load_landing,
            constant_load_floating,
        }
    }

    /// The landing beam over a plate: the beam's modes as in 2-D (its
    /// mass and stiffness now the whole aircraft's, not per width), a
    /// rigid roll after them with the roll inertia, and the plate's modes,
    /// whose mass m_p ab/4, stiffness m_p ab/4 ω² and hydrostatic
    /// stiffness ρ g ab/4 are diagonal (the products' orthogonality).
    fn on_plate(c: &Config) -> Structure {
        let lb = &c.landing_beam;
        let fp = c.floating_plate.as_ref().expect("a plate");
        let landing = landing_modes(c);
        let plate = PlateModes::of(fp);
        let roll = lb.roll_inertia.filter(|_| c.has_aircraft());
        let nb = lb.modes;
        let nl = nb + usize::from(roll.is_some());
        let nf = plate.len();
        let ml = lb.mass_per_length * lb.length / 4.0;
        let mp = fp.mass_per_area * plate.norm();
        let hydrostatic = c.water.density * c.gravity * plate.norm();
        let mass = DVector::from_fn(nl + nf, |i, _| match i {
            i if i < nb => ml,
            i if i < nl => roll.expect("the roll's inertia"),
            _ => mp,
        });
        let stiffness = DVector::from_fn(nl + nf, |i, _| match i {
            i if i < nb => ml * landing.omega()[i].powi(2),
            i if i < nl => 0.0,
            i => mp * plate.omega()[i - nl].powi(2) + hydrostatic,
        });
        let mut constant_load_landing = DVector::zeros(nl);
        if nb > 0 {
            constant_load_landing[0] = -lb.mass_per_length * c.gravity * lb.length / 2.0;
        }
        let mut constant_load_floating = DVector::zeros(nf);
        // (ρ d − m_p) g ∫∫Φ₁ dA: zero at floating equilibrium.
        let (a, b) = plate.half_sizes();
        constant_load_floating[0] = (c.water.density * fp.draft - fp.mass_per_area)
            * c.gravity
            * plate.integral(0, -a, a, -b, b);
        let gear = Gear::new(c, &landing, roll.is_some());
        Structure {
            landing,
            floating: Floating::Plate(plate),
            n_landing: nl,
            mass,
            stiffness,
            hydrostatic,
            gear,
            constant_load_landing,
            constant_load_floating,
        }
    }

    /// M_l: the landing beam's modes, and on a plate its roll if it rolls.
    pub fn n_landing(&self) -> usize {
        self.n_landing
    }

    /// The floating beam's modes, on the 2-D model's paths (its water, its
    /// outputs), which a plate never takes.
    ///
    /// # Panics
    /// On a plate's structure (a programming error).
    pub fn floating_beam(&self) -> &BeamModes {
        self.floating.beam().expect("a floating beam's model")
    }

    /// Whether the aircraft has a roll coordinate (the last of q).
    pub fn rolls(&self) -> bool {
        self.n_landing > self.landing.len()
    }

    /// M_f.
    pub fn n_floating(&self) -> usize {
        self.floating.len()
    }

    /// M_l + M_f.
    pub fn dim(&self) -> usize {
        self.mass.len()
    }

    /// Static modal solution of the whole structure under gravity and the
    /// gear preloads with the aircraft parked at `x_contact`, every unit
    /// acting: K̃ x = R.
    pub fn static_solution(&self, x_contact: f64) -> DVector<f64> {
        let st = self;
        let n = st.dim();
        let nl = st.n_landing();
        let mut k = DMatrix::from_diagonal(&st.stiffness);
        let mut r = DVector::zeros(n);
        r.rows_mut(0, nl).copy_from(&st.constant_load_landing);
        r.rows_mut(nl, n - nl).copy_from(&st.constant_load_floating);
        let mut g = DVector::zeros(n);
        for (u, unit) in st.gear.units.iter().enumerate() {
            st.gear_row(u, x_contact, &mut g);
            k += &g * g.transpose() * unit.spring;
            r += &g * (unit.spring * unit.precompression);
        }
        // A mode with no stiffness and no load (the landing beam's pitch on
        // units all at its centre): hold it at zero.
        for i in 0..n {
            if k.row(i).iter().all(|&v| v == 0.0) {
                k[(i, i)] = 1.0;
            }
        }
        k.lu().solve(&r).expect("static stiffness is regular")
    }

    /// Unit `u`'s row g_u = [ψ(x̄_u); −Φ(X_C + x̄_u)] into `g` (length M_l + M_f).
    pub fn gear_row(&self, u: usize, x_contact: f64, g: &mut DVector<f64>) {
        self.gear
            .row(u, &self.floating, x_contact, g.as_mut_slice());
    }

    /// Natural frequencies (Hz) of the landing beam on its gear with the
    /// units' lower ends held fixed (every unit acting), ascending.
    ///
    /// The paper's single unit acts at the centre, so only the symmetric
    /// modes (heave and odd m) couple to it: they are solved together; pitch
    /// stays at exactly 0 and the antisymmetric elastic modes keep their dry
    /// frequencies. Units off the centre couple every mode: one eigenproblem
    /// of K^(l) + Σ K_u ψ_u ψ_uᵀ.
    pub fn grounded_landing_frequencies(&self) -> Vec<f64> {
        // The beam's modes (a roll is rigid and has no frequency on a
        // grounded gear worth listing beside them).
        let nl = self.landing.len();
        if nl == 0 {
            return Vec::new(); // no aircraft
        }
        let centred = self.gear.units.iter().all(|u| u.position == 0.0);
        let modes: Vec<usize> = if centred {
            (0..nl).filter(|&i| i % 2 == 0).collect()
        } else {
            (0..nl).collect()
        };
        let k = DMatrix::from_fn(modes.len(), modes.len(), |a, b| {
            let (i, j) = (modes[a], modes[b]);
            let d = if i == j { self.stiffness[i] } else { 0.0 };
            d + self
                .gear
                .units
                .iter()
                .map(|u| u.spring * u.psi[i] * u.psi[j])
                .sum::<f64>()
        });
        // M is a multiple of I: the eigenvalues of K/m are ω².
        let m = self.mass[0];
        let two_pi = 2.0 * std::f64::consts::PI;
        let mut f: Vec<f64> = nalgebra::SymmetricEigen::new(k / m)
            .eigenvalues
            .iter()
            .map(|&w2| w2.max(0.0).sqrt() / two_pi)
            .collect();
        if centred {
            f.extend((1..nl).step_by(2).map(|i| self.landing.omega()[i] / two_pi));
        }
        f.sort_by(f64::total_cmp);
        f
    }
}

/// The landing beam's dry modes ψ.
fn landing_modes(c: &Config) -> BeamModes {
    let lb = &c.landing_beam;
    BeamModes::new(
        lb.length,
        lb.bending_stiffness,
        lb.mass_per_length,
        lb.modes,
    )
}
