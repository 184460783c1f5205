//! Problem and solution types of the solver, and the validation of a problem.
//!
//! Conventions follow DISORT (Stamnes et al. 1988, 2000): layers from top to bottom, optical depth
//! measured from the top, `umu > 0` is upward-travelling radiance, `phi` is the azimuth of the
//! propagation direction, phase-function moments `chi_k` with `chi_0 = 1` and
//! `P(cos Θ) = Σ (2k+1) chi_k P_k(cos Θ)`.
use crate::RtError;

/// Single-scattering phase function of a layer.
#[derive(Debug, Clone, PartialEq)]
pub enum PhaseFunction {
    /// `P = 1`.
    Isotropic,
    /// Rayleigh, `P = 3/4 (1 + cos² Θ)`, i.e. `chi_2 = 0.1` (no depolarisation).
    Rayleigh,
    /// Henyey–Greenstein with asymmetry `g` (`|g| < 1`), `chi_k = g^k`.
    HenyeyGreenstein { g: f64 },
    /// Legendre moments `chi_0..chi_n` with `chi_0 == 1`.
    Moments(Vec<f64>),
}

/// One homogeneous layer.
#[derive(Debug, Clone, PartialEq)]
pub struct Layer {
    /// Optical thickness (extinction), `>= 0`.
    pub dtau: f64,
    /// Single-scattering albedo in `[0, 1]`.
    pub ssa: f64,
    /// Phase function.
    pub phase: PhaseFunction,
}

/// What the solver computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutputMode {
    /// Fluxes and mean intensity only (`uu` is empty); only the azimuthal mode m = 0 is solved.
    FluxesOnly,
    /// Fluxes plus the azimuthally averaged radiance (mode m = 0 and azimuth-averaged corrections),
    /// which is the full radiance for `umu = ±1` (nadir/zenith). Every `phi` column holds the same value.
    FluxesAndAzimuthAveraged,
    /// Fluxes and the azimuth-dependent radiance field (all Fourier modes that can contribute).
    Full,
}

/// A plane-parallel problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Layers from top to bottom.
    pub layers: Vec<Layer>,
    /// Number of streams (even, 2..=128).
    pub nstr: usize,
    /// Number of phase moments used (`chi_0..chi_nmom`); `None` uses every given moment (and the exact
    /// Henyey–Greenstein function in the single-scattering correction).
    pub nmom: Option<usize>,
    /// Cosine of the solar zenith angle, `(0, 1]`.
    pub umu0: f64,
    /// Azimuth of the solar beam, degrees.
    pub phi0_deg: f64,
    /// Beam irradiance on a plane normal to the beam at the top (the horizontal direct flux is `umu0*fbeam`).
    pub fbeam: f64,
    /// Intensity of isotropic illumination at the top (downward flux `pi*fisot`).
    pub fisot: f64,
    /// Lambertian albedo of the ground, `[0, 1]`.
    pub albedo: f64,
    /// Output optical depths (unscaled, from the top), within `[0, Σ dtau]`.
    pub utau: Vec<f64>,
    /// Output polar-angle cosines, non-zero, `umu > 0` upward.
    pub umu: Vec<f64>,
    /// Output azimuths (propagation direction), degrees.
    pub phi_deg: Vec<f64>,
    /// What to compute.
    pub mode: OutputMode,
}

/// Result of a solve; arrays are indexed by the `utau` levels.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Solution {
    /// Direct-beam flux on a horizontal plane, `umu0*fbeam*exp(-utau/umu0)`.
    pub rfldir: Vec<f64>,
    /// Diffuse downward flux.
    pub rfldn: Vec<f64>,
    /// Diffuse upward flux.
    pub flup: Vec<f64>,
    /// Mean intensity (direct + diffuse) / 4π.
    pub uavg: Vec<f64>,
    /// Diffuse intensity `uu[iu][lu][j]` at `umu[iu]`, `utau[lu]`, `phi[j]` (empty in `FluxesOnly`).
    pub uu: Vec<Vec<Vec<f64>>>,
}

/// Largest supported number of streams.
pub const MAX_STREAMS: usize = 128;

fn invalid(field: impl Into<String>, message: impl Into<String>) -> RtError {
    RtError::Invalid {
        field: field.into(),
        message: message.into(),
    }
}

/// `field` names the value; it is built only when the check fails (validation runs on every solve).
fn check_finite<S: Into<String>>(field: impl FnOnce() -> S, v: f64) -> Result<(), RtError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(invalid(
            field(),
            format!("must be a finite number, got {v}"),
        ))
    }
}

impl Problem {
    /// Checks every field; the error names the offending field and the expected form.
    pub fn validate(&self) -> Result<(), RtError> {
        if self.layers.is_empty() {
            return Err(invalid("layers", "at least one layer is required"));
        }
        if self.nstr < 2 || self.nstr % 2 != 0 || self.nstr > MAX_STREAMS {
            return Err(invalid(
                "nstr",
                format!(
                    "must be an even number of streams in 2..={MAX_STREAMS}, got {}",
                    self.nstr
                ),
            ));
        }
        for (i, l) in self.layers.iter().enumerate() {
            let f = |name: &str| format!("layers[{i}].{name}");
            check_finite(|| f("dtau"), l.dtau)?;
            if l.dtau < 0.0 {
                return Err(invalid(
                    f("dtau"),
                    format!("optical thickness must be >= 0, got {}", l.dtau),
                ));
            }
            check_finite(|| f("ssa"), l.ssa)?;
            if !(0.0..=1.0).contains(&l.ssa) {
                return Err(invalid(
                    f("ssa"),
                    format!("single-scattering albedo must be in [0, 1], got {}", l.ssa),
                ));
            }
            match &l.phase {
                PhaseFunction::Isotropic | PhaseFunction::Rayleigh => {}
                PhaseFunction::HenyeyGreenstein { g } => {
                    check_finite(|| f("phase.g"), *g)?;
                    if g.abs() >= 1.0 {
                        return Err(invalid(
                            f("phase.g"),
                            format!("asymmetry parameter must satisfy |g| < 1, got {g}"),
                        ));
                    }
                }
                PhaseFunction::Moments(m) => {
                    if m.is_empty() || (m[0] - 1.0).abs() > 1e-6 {
                        return Err(invalid(
                            f("phase.moments"),
                            format!(
                                "Legendre moments must start with chi_0 = 1, got {:?}",
                                m.first()
                            ),
                        ));
                    }
                    for (k, &c) in m.iter().enumerate() {
                        if !c.is_finite() || c.abs() > 1.0 + 1e-6 {
                            return Err(invalid(
                                format!("layers[{i}].phase.moments[{k}]"),
                                format!("moments must be finite with |chi_k| <= 1, got {c}"),
                            ));
                        }
                    }
                }
            }
        }
        check_finite(|| "umu0", self.umu0)?;
        if !(self.umu0 > 0.0 && self.umu0 <= 1.0) {
            return Err(invalid(
                "umu0",
                format!(
                    "cosine of the solar zenith angle must be in (0, 1], got {}",
                    self.umu0
                ),
            ));
        }
        check_finite(|| "phi0", self.phi0_deg)?;
        for (name, v) in [("fbeam", self.fbeam), ("fisot", self.fisot)] {
            check_finite(|| name, v)?;
            if v < 0.0 {
                return Err(invalid(name, format!("illumination must be >= 0, got {v}")));
            }
        }
        check_finite(|| "albedo", self.albedo)?;
        if !(0.0..=1.0).contains(&self.albedo) {
            return Err(invalid(
                "albedo",
                format!("Lambertian albedo must be in [0, 1], got {}", self.albedo),
            ));
        }
        let total: f64 = self.layers.iter().map(|l| l.dtau).sum();
        if self.utau.is_empty() {
            return Err(invalid(
                "utau",
                "at least one output optical depth is required",
            ));
        }
        for (i, &t) in self.utau.iter().enumerate() {
            check_finite(|| format!("utau[{i}]"), t)?;
            if t < 0.0 || t > total * (1.0 + 1e-12) + 1e-300 {
                return Err(invalid(
                    format!("utau[{i}]"),
                    format!("output optical depth must be in [0, {total}] (the column), got {t}"),
                ));
            }
        }
        if self.mode != OutputMode::FluxesOnly {
            if self.umu.is_empty() {
                return Err(invalid(
                    "umu",
                    "radiance output needs at least one polar-angle cosine",
                ));
            }
            for (i, &u) in self.umu.iter().enumerate() {
                check_finite(|| format!("umu[{i}]"), u)?;
                if u == 0.0 || u.abs() > 1.0 {
                    return Err(invalid(
                        format!("umu[{i}]"),
                        format!("must be in [-1, 0) or (0, 1], got {u}"),
                    ));
                }
            }
            for (i, &p) in self.phi_deg.iter().enumerate() {
                check_finite(|| format!("phi[{i}]"), p)?;
            }
        }
        if let Some(n) = self.nmom
            && n > 10_000
        {
            return Err(invalid(
                "nmom",
                format!("at most 10000 moments are supported, got {n}"),
            ));
        }
        Ok(())
    }
}
