//! The ground floor: numerical building blocks with no physics in them.
//! Dense factorisations and products ([`linalg`]), Toeplitz matrices and
//! their inverses by FFT ([`toeplitz`]), spectra of evenly or unevenly
//! sampled histories ([`spectrum`]), Gauss–Legendre rules ([`quadrature`]),
//! conjugate gradients over a product ([`cg`]).

pub mod cg;
pub mod linalg;
pub mod quadrature;
pub mod spectrum;
pub mod toeplitz;
