//! Aerosol optical properties: the 6SV1.1 continental, maritime and urban models — spectral extinction relative
//! to 550 nm and single-scattering albedo from `luts/data/aerosol_6sv11_models_rel550.csv`, and the phase
//! function from `luts/aerosol_6s_phase.csv` (6S's own aerosol phase function, sampled at 2–180° and 19
//! wavelengths, turned into Legendre moments; 6S mixes its components with wavelength-dependent refractive
//! indices, which a constant-index Mie of the components missed by up to a factor 3 in the SWIR backscatter) —
//! or a parametric type: Ångström law τ(λ) = τ550 (λ/550)^−α, constant ssa and Henyey–Greenstein g.
//! [`mie_mixture`] keeps the Lorenz–Mie of the 6S basic components (WMO 1983 / 6S manual: lognormal dust-like
//! rm 0.5 µm σ 2.99, water-soluble 0.005 µm σ 2.99, oceanic 0.3 µm σ 2.51, soot 0.0118 µm σ 2.0, mixed by
//! volume, indices at 550 nm) as an independent check of the visible extinction.
//! Vertical profile: exponential with scale height H above the ground, τ(z1, z2) = τ550·(e^−(z1−zg)/H − e^−(z2−zg)/H).
use super::config::{AerosolModel, AerosolSection};
use super::csv_table::{Table, interp};
use super::mie::{BulkOptics, average, gauss_legendre, legendre_moments, lognormal_nodes};
use nalgebra::Complex;
use std::f64::consts::PI;
use std::sync::OnceLock;

const AEROSOL_CSV: &str = include_str!("../../luts/data/aerosol_6sv11_models_rel550.csv");

/// A 6S basic component: lognormal number-median radius (µm), σ, refractive index n + ik at 550 nm.
#[derive(Debug, Clone, Copy)]
pub struct Component {
    pub name: &'static str,
    pub rm_um: f64,
    pub sigma: f64,
    pub m: (f64, f64),
}

/// The four 6S basic components.
pub const DUST: Component = Component {
    name: "dust-like",
    rm_um: 0.5,
    sigma: 2.99,
    m: (1.53, 0.008),
};
pub const WATER_SOLUBLE: Component = Component {
    name: "water-soluble",
    rm_um: 0.005,
    sigma: 2.99,
    m: (1.53, 0.006),
};
pub const OCEANIC: Component = Component {
    name: "oceanic",
    rm_um: 0.3,
    sigma: 2.51,
    m: (1.381, 4.26e-9),
};
pub const SOOT: Component = Component {
    name: "soot",
    rm_um: 0.0118,
    sigma: 2.0,
    m: (1.75, 0.44),
};

/// Volume fractions of the 6S models (dust, water-soluble, oceanic, soot).
pub fn volume_fractions(model: AerosolModel) -> Option<[f64; 4]> {
    match model {
        AerosolModel::Continental => Some([0.70, 0.29, 0.0, 0.01]),
        AerosolModel::Maritime => Some([0.0, 0.05, 0.95, 0.0]),
        AerosolModel::Urban => Some([0.17, 0.61, 0.0, 0.22]),
        _ => None,
    }
}

/// Mie optics of a 6S model mixture at λ (per particle of the mixture), constant component indices.
pub fn mie_mixture(model: AerosolModel, lambda_nm: f64) -> Option<BulkOptics> {
    let fr = volume_fractions(model)?;
    let comps = [DUST, WATER_SOLUBLE, OCEANIC, SOOT];
    let mut parts = Vec::new();
    for (c, &f) in comps.iter().zip(&fr) {
        if f <= 0.0 {
            continue;
        }
        let ls = c.sigma.ln();
        let mean_volume =
            4.0 / 3.0 * std::f64::consts::PI * c.rm_um.powi(3) * (4.5 * ls * ls).exp();
        let nodes = lognormal_nodes(
            c.rm_um,
            c.sigma,
            (c.rm_um * (-4.5 * ls).exp()).max(1e-3),
            (c.rm_um * (6.0 * ls).exp()).min(100.0),
            140,
        );
        parts.push((
            f / mean_volume,
            average(&nodes, lambda_nm * 1e-3, Complex::new(c.m.0, c.m.1)),
        ));
    }
    Some(BulkOptics::mix(&parts))
}

/// Number of phase-function moments tabulated for the 6S models.
pub const N_MOMENTS: usize = 1000;

const PHASE_6S_CSV: &str = include_str!("../../luts/aerosol_6s_phase.csv");

/// Angle below which 6S's phase function is not sampled (deg): the rest of its normalisation is the
/// diffraction peak (see [`moments_from_samples`]).
const PHASE_MIN_ANGLE_DEG: f64 = 2.0;

/// Legendre moments χ0..=χ`nmom` of a phase function sampled at scattering angles (deg, ascending) with 6S's
/// normalisation (mean over the sphere = 1): log-linear in angle between samples; inside the unsampled forward
/// cone Θ < Θc (the first sample) a smooth peak P(Θ) = Pc + (P0 − Pc)(1 − Θ/Θc)² carries the rest of the
/// normalisation (the diffraction peak), so the function is continuous and its series converges at side angles.
pub fn moments_from_samples(angles_deg: &[f64], phase: &[f64], nmom: usize) -> Vec<f64> {
    moments_from_samples_with(angles_deg, phase, nmom, &moment_quadrature(nmom))
}

/// Gauss–Legendre quadrature that resolves χ0..=`nmom` of a sampled phase function (2·nmom + 200 nodes).
fn moment_quadrature(nmom: usize) -> (Vec<f64>, Vec<f64>) {
    gauss_legendre(2 * nmom + 200)
}

/// [`moments_from_samples`] on a given quadrature (shared by all wavelengths of a table).
fn moments_from_samples_with(
    angles_deg: &[f64],
    phase: &[f64],
    nmom: usize,
    (mus, wts): &(Vec<f64>, Vec<f64>),
) -> Vec<f64> {
    let logp: Vec<f64> = phase.iter().map(|p| p.max(1e-12).ln()).collect();
    let theta_c = angles_deg[0].to_radians();
    let pc = phase[0];
    let mut p: Vec<f64> = mus
        .iter()
        .map(|&mu| {
            let th = mu.clamp(-1.0, 1.0).acos();
            if th < theta_c {
                0.0
            } else {
                interp(angles_deg, &logp, th.to_degrees()).exp()
            }
        })
        .collect();
    let outside = 0.5 * p.iter().zip(wts).map(|(a, w)| a * w).sum::<f64>();
    // ½∫cone [Pc + (P0 − Pc)(1 − Θ/Θc)²] sinΘ dΘ ≈ Θc²/4 · (Pc + (P0 − Pc)/6) = 1 − outside
    let remainder = (1.0 - outside).max(0.0);
    let p0 = (pc + 6.0 * (4.0 * remainder / (theta_c * theta_c) - pc)).max(pc);
    for (v, &mu) in p.iter_mut().zip(mus) {
        let th = mu.clamp(-1.0, 1.0).acos();
        if th < theta_c {
            let u = 1.0 - th / theta_c;
            *v = pc + (p0 - pc) * u * u;
        }
    }
    let norm = 0.5 * p.iter().zip(wts).map(|(a, w)| a * w).sum::<f64>();
    let v: Vec<f64> = p.iter().map(|a| a / norm).collect();
    legendre_moments(&v, mus, wts, 4.0 * PI, nmom)
}

/// 6S prints the phase function in a fixed-width field: forward values ≥ 100 overflow (`nan` or a truncated
/// number). Keep only finite samples, and inside 10° only those that do not decrease towards the forward
/// direction (the diffraction lobe is monotonic), scanning from 10° inwards.
fn forward_lobe_filtered(samples: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = samples
        .iter()
        .copied()
        .filter(|(a, p)| *a >= 10.0 && p.is_finite())
        .collect();
    let mut floor = out.first().map_or(0.0, |s| s.1);
    let mut inner: Vec<(f64, f64)> = Vec::new();
    for &(a, p) in samples.iter().rev().filter(|(a, _)| *a < 10.0) {
        if p.is_finite() && p >= floor {
            inner.push((a, p));
            floor = p;
        }
    }
    inner.reverse();
    inner.extend(out.drain(..));
    inner
}

/// Phase-function moments of the 6S models at 6S's sampled wavelengths: (wavelengths nm, moments), from
/// `luts/aerosol_6s_phase.csv` (6SV1.1's own aerosol phase function, see `luts/README.md`).
fn moment_table(model: AerosolModel) -> &'static (Vec<f64>, Vec<Vec<f64>>) {
    static T: [OnceLock<(Vec<f64>, Vec<Vec<f64>>)>; 3] =
        [OnceLock::new(), OnceLock::new(), OnceLock::new()];
    let (i, name) = match model {
        AerosolModel::Continental => (0, "continental"),
        AerosolModel::Maritime => (1, "maritime"),
        _ => (2, "urban"),
    };
    T[i].get_or_init(|| {
        let t = Table::parse("luts/aerosol_6s_phase.csv", PHASE_6S_CSV)
            .expect("embedded 6S phase table is well formed");
        let key = Some(name);
        let wl = t.column("wavelength_nm", key).unwrap_or_default();
        let ang = t.column("scattering_angle_deg", key).unwrap_or_default();
        let ph = t.column("phase_function_i", key).unwrap_or_default();
        let mut nodes: Vec<f64> = wl.clone();
        nodes.dedup();
        let quadrature = moment_quadrature(N_MOMENTS);
        let moments = super::once_tables::par_map(&nodes, |&l| {
            let mut s: Vec<(f64, f64)> = wl
                .iter()
                .zip(ang.iter().zip(&ph))
                .filter(|(w, (a, _))| **w == l && **a >= PHASE_MIN_ANGLE_DEG - 1e-9)
                .map(|(_, (a, p))| (*a, *p))
                .collect();
            s.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (a, p): (Vec<f64>, Vec<f64>) = forward_lobe_filtered(&s).into_iter().unzip();
            moments_from_samples_with(&a, &p, N_MOMENTS, &quadrature)
        });
        (nodes, moments)
    })
}

struct SixsTable {
    models: Vec<(String, Vec<f64>, Vec<f64>, Vec<f64>)>,
}

fn sixs_table() -> &'static SixsTable {
    static T: OnceLock<SixsTable> = OnceLock::new();
    T.get_or_init(|| {
        let t = Table::parse("luts/data/aerosol_6sv11_models_rel550.csv", AEROSOL_CSV)
            .expect("embedded aerosol table is well formed");
        let models = ["continental", "maritime", "urban"]
            .iter()
            .map(|m| {
                let key = Some(*m);
                (
                    m.to_string(),
                    t.column("wavelength_nm", key).unwrap_or_default(),
                    t.column("aerosol_optical_depth_rel550", key)
                        .unwrap_or_default(),
                    t.column("aerosol_ssa", key).unwrap_or_default(),
                )
            })
            .collect();
        SixsTable { models }
    })
}

/// Spectral aerosol optics of one configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct AerosolOptics {
    pub section: AerosolSection,
}

/// Aerosol properties at one wavelength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AerosolAt {
    /// Column optical depth above the ground.
    pub tau: f64,
    pub ssa: f64,
    pub g: f64,
}

impl AerosolOptics {
    pub fn new(section: &AerosolSection) -> Self {
        Self {
            section: section.clone(),
        }
    }

    /// Column optical depth, ssa and HG g at λ (the 6S tables end at 2500 nm and are held constant beyond).
    pub fn at(&self, lambda_nm: f64) -> AerosolAt {
        let s = &self.section;
        match s.model {
            AerosolModel::None => AerosolAt {
                tau: 0.0,
                ssa: 1.0,
                g: 0.0,
            },
            AerosolModel::Parametric => AerosolAt {
                tau: s.aot550 * (lambda_nm / 550.0).powf(-s.angstrom_exponent),
                ssa: s.ssa,
                g: s.asymmetry_g,
            },
            m => {
                let idx = match m {
                    AerosolModel::Continental => 0,
                    AerosolModel::Maritime => 1,
                    _ => 2,
                };
                let (_, wl, rel, ssa) = &sixs_table().models[idx];
                let (nodes, mom) = moment_table(m);
                let ln_nodes: Vec<f64> = nodes.iter().map(|v| v.ln()).collect();
                let g1: Vec<f64> = mom.iter().map(|c| c[1]).collect();
                let g = interp(&ln_nodes, &g1, lambda_nm.ln());
                AerosolAt {
                    tau: s.aot550 * interp(wl, rel, lambda_nm),
                    ssa: interp(wl, ssa, lambda_nm),
                    g,
                }
            }
        }
    }

    /// Phase-function moments χ0..=nmom at λ for the 6S models (6S's own phase function, interpolated in
    /// ln λ); `None` for the parametric model (Henyey–Greenstein with g) and no aerosol. Beyond the
    /// tabulated moments the HG continuation g^k is used.
    pub fn moments(&self, lambda_nm: f64, nmom: usize) -> Option<Vec<f64>> {
        let m = self.section.model;
        volume_fractions(m)?;
        let (nodes, t) = moment_table(m);
        let x = lambda_nm.ln();
        let nodes: Vec<f64> = nodes.iter().map(|v| v.ln()).collect();
        let i = nodes.partition_point(|&v| v <= x).clamp(1, nodes.len() - 1) - 1;
        let w = ((x - nodes[i]) / (nodes[i + 1] - nodes[i])).clamp(0.0, 1.0);
        let g = self.at(lambda_nm).g;
        Some(
            (0..=nmom)
                .map(|k| {
                    if k <= N_MOMENTS {
                        t[i][k] * (1.0 - w) + t[i + 1][k] * w
                    } else {
                        g.powi(k as i32)
                    }
                })
                .collect(),
        )
    }

    /// Fraction of the column optical depth between altitudes z1 < z2 (km) above a ground at zg (exponential).
    pub fn fraction_between(&self, zg_km: f64, z1_km: f64, z2_km: f64) -> f64 {
        let h = self.section.scale_height_km;
        (-(z1_km - zg_km).max(0.0) / h).exp() - (-(z2_km - zg_km).max(0.0) / h).exp()
    }
}
