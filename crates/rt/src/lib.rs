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
//!    `G e^{∓kτ}` from the half-size product `(α-β)(α+β)` of the DISORT eigenproblem, made
//!    *symmetric* (Cholesky-reduced `Lᵀ B L`, see [`homogeneous`]) and solved by Householder
//!    tridiagonalisation + implicit QL on flat, reused buffers ([`symeig`]); the beam particular
//!    solution `Z e^{-τ/μ0}` from the same factors in `O(nn²)` (no `nstr × nstr` LU).
//! 4. The **boundary-condition system** (top illumination, continuity at interfaces, Lambertian ground)
//!    in DISORT's scaled form — each exponential is referenced to the layer boundary it decays from, so
//!    every matrix entry is ≤ 1 and any optical thickness is stable — solved by block elimination
//!    layer by layer (`2nn × 2nn` blocks with partial pivoting, [`bvp`]): `≈ 15 nn³` per interface
//!    instead of `≈ 36 nn³` per layer for DISORT's band LU (kept in [`banded`] for its dense kernels).
//! 5. **Radiances at user angles and levels** by integrating the source function analytically
//!    (closed forms in [`integrate`]); the levels may lie inside layers. The exponentials of every
//!    segment are computed once per mode and shared by all user directions, with `expm1` only where a
//!    difference of exponentials would cancel.
//! 6. **Nakajima–Tanaka TMS + IMS** corrections ([`correction`]) so that radiances of forward-peaked
//!    phase functions (aerosol, cloud) are accurate with few streams (`intensity_correction = false`
//!    in the JSON input, or [`Solver::set_intensity_correction`], switches them off; DISORT 4's
//!    `old_intensity_correction = false` is refused).
//!
//! The alternative, adding–doubling, needs many doubling steps for thick layers and a separate
//! interpolation for user angles and interior levels; the eigen-solution is exact in τ (one step per
//! layer whatever its thickness, user levels anywhere at no extra cost) and its cost scales as
//! `L·nstr³` per mode. Speed comes from solving only the modes that can contribute: fluxes and nadir or
//! zenith radiance need `m = 0` only ([`OutputMode`]), a factor ≈ `nstr` less work than the full field,
//! and several ground albedos share the layer solutions ([`Solver::solve_albedos`]).
//!
//! # Speed (measured)
//!
//! `chimes bench rt` (two-layer aerosol / thin-cloud cases; cdisort 2.1.3 through `nanodisort` timed in
//! the same run; minimum wall time over repeated solves, which rejects preemption on the shared
//! 2-core machine), the previous version (band LU, `nalgebra` eigen-solver and `nstr × nstr` LU for
//! the particular solution) and this one run back to back, ratio = cdisort time / chimes-rt time:
//!
//! | nstr | fluxes + nadir, aerosol / cloud | full field, aerosol / cloud |
//! |---|---|---|
//! | 4  | 1.45 / 1.45 → 2.2 / 2.2 | 1.7 / 1.7 → 2.2 / 2.1 |
//! | 8  | 1.46 / 1.44 → 2.2 / 2.2 | 1.6 / 1.5 → 2.1 / 2.0 |
//! | 16 | 1.43 / 1.38 → 2.2 / 2.2 | 1.3 / 1.1 → 1.8 / 1.8 |
//! | 32 | 1.36 / 1.35 → 2.5 / 2.4 | 1.1 / 1.1 → 1.7 / 1.7 |
//!
//! at equal error (same streams, same delta-M + TMS/IMS: the errors against the 64-stream reference
//! agree with cdisort's to the printed digits). Own time per solve, fluxes + nadir: 6.4 → 4.2 µs (4
//! streams), 29 → 18.6 µs (16), 119 → 66 µs (32); full field at 32 streams 2.99 → 1.98 ms.
//! Instruction counts (callgrind, `examples/rt_loop`, aerosol case, per solve, fluxes + nadir):
//! 4 streams 93k → 55k, 16 streams 470k → 278k, 32 streams 2.2M → 1.07M; with 11 layers at 32
//! streams 12.3M → 6.4M. The 5× goal for fluxes + nadir is not reached: what remains is spread over
//! the eigen-solver, the block eliminations (tiny matrices, loop overhead dominates), the source
//! integrals and the 257-moment single-scattering correction, none above a quarter of the time.
//!
//! Numerical safeguards: conservative scattering uses the exact linear-in-τ pair (no dithering of the
//! albedo) whenever `ω' = 1` or the smallest `k²` is at the eigen-solver's round-off level; the beam
//! resonance `k μ0 = 1` (e.g. `μ0` at a quadrature node in a non-scattering layer) shifts `μ0` of the
//! discrete solution by 3e-7 relative, and `|μ| = μ0` or `kμ = 1` in the source integrals are handled
//! by a stable exponential-difference primitive.
pub mod banded;
pub mod bvp;
pub mod correction;
pub mod dense;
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
