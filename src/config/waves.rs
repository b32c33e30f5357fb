//! Incident waves: linear (Airy) waves along ±X, regular or from a sea
//! spectrum (docs/model.md §5, "Incident waves"). Data only: the rules each
//! field obeys are in `rules`; the defaults that need the dispersion
//! relation (the ramp of a wave given by its length) are resolved by
//! [`crate::plan::resolve`].

use serde::{Deserialize, Serialize};

/// The incident wave field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Waves {
    /// One regular wave, η = a cos(±kX − ωt + φ₀).
    Regular {
        /// Amplitude a (m, > 0).
        amplitude: f64,
        /// Period T (s); give it or `wavelength`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        period: Option<f64>,
        /// Wavelength λ (m); give it or `period`.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        wavelength: Option<f64>,
        /// Phase φ₀ (rad) of the elevation at X = 0, t = 0 (before the
        /// ramp); default 0: a crest at the deck's middle.
        #[serde(default)]
        phase: f64,
        /// Ramp time t_r (s, > 0) over which the wave grows from zero;
        /// default two periods.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        ramp: Option<f64>,
        /// Which way the waves travel; default `+x`, the way the aircraft
        /// rolls (`-x` meets it head on).
        #[serde(default)]
        direction: Heading,
    },
    /// A sea state: components drawn from a spectrum with random phases.
    Irregular {
        /// The spectrum's form.
        spectrum: SeaSpectrum,
        /// Significant wave height H_s = 4√m₀ (m, > 0).
        significant_height: f64,
        /// Peak period T_p (s, > 0).
        peak_period: f64,
        /// JONSWAP's peak enhancement γ (≥ 1); default 3.3; not for
        /// Pierson–Moskowitz (γ = 1).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        gamma: Option<f64>,
        /// Number of components (≥ 1); default 100.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        components: Option<usize>,
        /// Seed of the random phases; default 1. The same seed gives the
        /// same sea, bit for bit.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        seed: Option<u64>,
        /// Ramp time t_r (s, > 0); default two peak periods.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        ramp: Option<f64>,
        /// Which way the waves travel; default `+x`.
        #[serde(default)]
        direction: Heading,
    },
}

/// The spectra of an irregular sea.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SeaSpectrum {
    /// JONSWAP (Hasselmann et al. 1973): a fetch-limited sea, peak
    /// enhanced by γ.
    Jonswap,
    /// Pierson–Moskowitz (1964) in its two-parameter (H_s, T_p) form: a
    /// fully developed sea, JONSWAP with γ = 1.
    PiersonMoskowitz,
}

/// The direction waves travel in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Heading {
    /// Towards +X.
    #[default]
    #[serde(rename = "+x")]
    PlusX,
    /// Towards −X.
    #[serde(rename = "-x")]
    MinusX,
}

impl Heading {
    /// +1 towards +X, −1 towards −X.
    pub fn sign(self) -> f64 {
        match self {
            Heading::PlusX => 1.0,
            Heading::MinusX => -1.0,
        }
    }
}

/// JONSWAP's default peak enhancement.
pub const DEFAULT_GAMMA: f64 = 3.3;
/// Default number of components of an irregular sea.
pub const DEFAULT_COMPONENTS: usize = 100;
/// Default seed of an irregular sea's phases.
pub const DEFAULT_SEED: u64 = 1;
/// Default ramp, in periods (peak periods).
pub const DEFAULT_RAMP_PERIODS: f64 = 2.0;

impl Waves {
    /// The ramp time (s), if resolved or given.
    pub fn ramp(&self) -> Option<f64> {
        match self {
            Waves::Regular { ramp, .. } | Waves::Irregular { ramp, .. } => *ramp,
        }
    }

    /// The direction of travel.
    pub fn heading(&self) -> Heading {
        match self {
            Waves::Regular { direction, .. } | Waves::Irregular { direction, .. } => *direction,
        }
    }

    /// The kind as written (`regular`, `irregular`).
    pub fn kind(&self) -> &'static str {
        match self {
            Waves::Regular { .. } => "regular",
            Waves::Irregular { .. } => "irregular",
        }
    }
}
