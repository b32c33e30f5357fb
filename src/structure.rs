//! The two beams in their dry modes and the gear between them (paper
//! eq. 20–30, MODEL.md §4).
//!
//! Modal state x = [q; Q]: M_l landing-beam then M_f floating-beam
//! coordinates (m). The gear couples them through the row
//! g(t) = [ψ(0), −Φ(X_C(t))]: the spring and damper add K g gᵀ and C g gᵀ,
//! the only parts of the structural matrices that change with time.

use crate::config::Config;
use crate::modes::BeamModes;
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
    /// Landing-beam mode values at its centre, ψ(0).
    pub psi_centre: DVector<f64>,
    /// Gear spring K (N/m).
    pub spring: f64,
    /// Gear damper C (N s/m).
    pub damper: f64,
    /// s0 = l_K − gap_0: the spring's initial compression (m); the preload
    /// is K s0.
    pub precompression: f64,
    /// Constant modal loads: landing-beam gravity, floating-beam gravity
    /// plus buoyancy (zero at equilibrium), and the preload K s0 g.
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
        let psi_centre = DVector::from_fn(nl, |i, _| landing.value(i, 0.0));
        let mut constant_load_landing = DVector::zeros(nl);
        // F_g^(l) = −m_l g ∫ψᵀ = −(m_l g l/2) e_1.
        constant_load_landing[0] = -lb.mass_per_length * c.gravity * lb.length / 2.0;
        let mut constant_load_floating = DVector::zeros(nf);
        // F_g^(f) + F̄_d = (ρ d − m_f) g L/2 e_1: zero at floating equilibrium.
        constant_load_floating[0] =
            (c.water.density * fb.draft - fb.mass_per_length) * c.gravity * fb.length / 2.0;
        let gap0 = c.touchdown.z - 0.5 * fb.thickness;
        Structure {
            landing,
            floating,
            mass,
            stiffness,
            hydrostatic,
            psi_centre,
            spring: c.gear.stiffness,
            damper: c.gear.damping,
            precompression: c.gear.free_length - gap0,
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

    /// The gear row g = [ψ(0); −Φ(X_C)] into `g` (length M_l + M_f).
    pub fn gear_row(&self, x_contact: f64, g: &mut DVector<f64>) {
        let nl = self.n_landing();
        for i in 0..nl {
            g[i] = self.psi_centre[i];
        }
        for k in 0..self.n_floating() {
            g[nl + k] = -self.floating.value(k, x_contact);
        }
    }

    /// Natural frequencies (Hz) of the landing beam on its spring with the
    /// spring's lower end held fixed, ascending. The spring acts at the
    /// centre, so only the symmetric modes (heave and odd m) couple to it:
    /// they are solved together; pitch stays at exactly 0 and the
    /// antisymmetric elastic modes keep their dry frequencies.
    pub fn grounded_landing_frequencies(&self) -> Vec<f64> {
        let nl = self.n_landing();
        let sym: Vec<usize> = (0..nl).filter(|&i| i % 2 == 0).collect();
        let k = DMatrix::from_fn(sym.len(), sym.len(), |a, b| {
            let (i, j) = (sym[a], sym[b]);
            let d = if i == j { self.stiffness[i] } else { 0.0 };
            d + self.spring * self.psi_centre[i] * self.psi_centre[j]
        });
        // M is a multiple of I: the eigenvalues of K/m are ω².
        let m = self.mass[0];
        let two_pi = 2.0 * std::f64::consts::PI;
        let mut f: Vec<f64> = nalgebra::SymmetricEigen::new(k / m)
            .eigenvalues
            .iter()
            .map(|&w2| w2.max(0.0).sqrt() / two_pi)
            .collect();
        f.extend((1..nl).step_by(2).map(|i| self.landing.omega()[i] / two_pi));
        f.sort_by(f64::total_cmp);
        f
    }
}
