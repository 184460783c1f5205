//! chimes-rt: plane-parallel, multi-layer, solar multiple-scattering radiative transfer with the
//! accuracy of DISORT (Stamnes et al. 1988), for the embedded atmosphere of chimes (paper sections
//! 2.3.1 and 5.1, where MODTRAN's DISORT provides the multiple scattering).
//!
//! This crate is standalone (no dependency on the `chimes` crate). Its problem/solution layout follows
//! the DISORT conventions documented in `../shared/refs/disort/README.md` (umu > 0 upward-travelling,
//! phi the propagation azimuth, Legendre moments chi_k with chi_0 = 1).
//!
//! # Method and why
//!
//! Discrete ordinates with analytic eigen-solutions, as DISORT:
//!
//! 1. **Delta-M** scaling of every layer with `f = chi_nstr` ([`phase`]).
//! 2. **Double-Gauss** quadrature, `nstr/2` nodes per hemisphere ([`quadrature`]).
//! 3. **Fourier azimuth modes** `m = 0..nstr-1`; per mode and layer the homogeneous solutions
//!    `G e^{∓kτ}` from a *symmetric* `nstr/2`-size eigenproblem (Cholesky-reduced, see [`homogeneous`]),
//!    and the beam particular solution `Z e^{-τ/μ0}` from a `nstr × nstr` linear system.
//! 4. The **boundary-condition system** (top illumination, continuity at interfaces, Lambertian ground)
//!    in DISORT's scaled form — each exponential is referenced to the layer boundary it decays from, so
//!    every matrix entry is ≤ 1 and any optical thickness is stable — solved by banded LU ([`banded`]).
//! 5. **Radiances at user angles and levels** by integrating the source function analytically
//!    (closed forms in [`integrate`]); the levels may lie inside layers.
//! 6. **Nakajima–Tanaka TMS + IMS** corrections ([`correction`]) so that radiances of forward-peaked
//!    phase functions (aerosol, cloud) are accurate with few streams.
//!
//! The alternative, adding–doubling, needs many doubling steps for thick layers and a separate
//! interpolation for user angles and interior levels; the eigen-solution is exact in τ (one step per
//! layer whatever its thickness, user levels anywhere at no extra cost) and its cost scales as
//! `L·nstr³` per mode. Speed comes from solving only the modes that can contribute: fluxes and nadir or
//! zenith radiance need `m = 0` only ([`OutputMode`]), a factor ≈ `nstr` less work than the full field.
//!
//! Numerical safeguards: conservative scattering uses the exact linear-in-τ pair (no dithering of the
//! albedo), the beam resonance `k μ0 = 1` (e.g. `μ0` at a quadrature node in a non-scattering layer)
//! shifts `μ0` of the discrete solution by 3e-7 relative, and `|μ| = μ0` or `kμ = 1` in the source
//! integrals are handled by a stable exponential-difference primitive.
pub mod banded;
pub mod bvp;
pub mod correction;
pub mod homogeneous;
pub mod integrate;
pub mod json;
pub mod legendre;
pub mod phase;
pub mod problem;
pub mod quadrature;
pub mod solver;
pub mod symeig;

pub use problem::{Layer, OutputMode, PhaseFunction, Problem, Solution};
pub use solver::Solver;

/// Errors of the solver.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RtError {
    /// An input field with an invalid value; the message says what is expected.
    #[error("{field}: {message}")]
    Invalid { field: String, message: String },
    /// A numerical failure (should not happen for valid input; please report the problem).
    #[error("numerical failure: {message}")]
    Numerical { message: String },
}

/// Solves one problem (allocates a fresh [`Solver`]; keep a `Solver` for repeated solves).
pub fn solve(p: &Problem) -> Result<Solution, RtError> {
    Solver::new().solve(p)
}
