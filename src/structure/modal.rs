//! The two beams in their dry modes and the gear between them (paper
//! eq. 20–30, docs/model.md §4).
//!
//! Modal state x = [q; Q]: M_l landing-beam then M_f floating-beam
//! coordinates (m). Each gear unit u couples them through its row
//! g_u(t) = [ψ(x̄_u), −Φ(X_C(t) + x̄_u)] ([`crate::structure::gear`]): while it acts its
//! spring and damper add K_u g_u g_uᵀ and C_u g_u g_uᵀ, the only parts of the
//! structural matrices that change with time.

use crate::config::Config;
use crate::structure::beam_modes::BeamModes;
use crate::structure::gear::Gear;
use nalgebra::{DMatrix, DVector};

/// Modal model of the landing beam, floating beam and gear.
#[derive(Debug, Clone)]
pub struct Structure {
    /// Landing-beam dry modes ψ (x̄ from its centre).
    pub landing: BeamModes,
    /// Floating-beam dry modes Φ (X̄ from its centre).
    pub floating: BeamModes,
    /// Diagonal of M̃ = diag(m_l l/4 I, m_f L/4 I) (kg·m).
    pub mass: DVector<f64>,
    /// Diagonal of the constant stiffness: K^(l), K^(f) + K_d (N/m · m).
    pub stiffness: DVector<f64>,
    /// Hydrostatic stiffness K_d = ρ g L/4 per floating mode (N).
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
        let lb = &c.landing_beam;
        let fb = &c.floating_beam;
        let landing = BeamModes::new(
            lb.length,
            lb.bending_stiffness,
            lb.mass_per_length,
            lb.modes,
        );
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
        let gear = Gear::new(c, &landing);
        Structure {
            landing,
            floating,
            mass,
            stiffness,
            hydrostatic,
            gear,
            constant_load_landing,
            constant_load_floating,
        }
    }

    /// M_l.
    pub fn n_landing(&self) -> usize {
        self.landing.len()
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
        let nl = self.n_landing();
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
