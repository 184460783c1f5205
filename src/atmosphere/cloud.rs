//! Water cloud slab (paper section 3.2, eqs. 24–25). Optical depth δ = 3·Cw·R/(2·ρw·r) (eq. 25; Cw g m⁻³,
//! R m, r m, ρw = 10⁶ g m⁻³) is the geometric-optics value (extinction efficiency 2); the spectral optical depth
//! is δ(λ) = δ·Q̄ext(λ)/2, with Q̄ext, droplet single-scattering albedo and asymmetry parameter from Lorenz–Mie on
//! the water refractive index of Hale & Querry (1973) (`luts/data/refractive_index_water_ice_soot_nacl.csv`),
//! averaged over a modified-gamma distribution (Hansen 1971) of effective radius r and effective variance 0.1.
//! Transmittance of the slab alone, eq. 24: τ = exp(−δ).
use super::config::{CloudSection, optical_depth_eq25};
use super::csv_table::{Table, interp};
use super::mie::{average, gamma_nodes};
use nalgebra::Complex;
use std::f64::consts::PI;
use std::sync::OnceLock;

const INDEX_CSV: &str = include_str!("../../luts/data/refractive_index_water_ice_soot_nacl.csv");
/// Effective variance of the droplet size distribution.
pub const VEFF: f64 = 0.1;
/// Wavelengths (nm) at which the droplet optics are computed (interpolated between).
pub const NODES_NM: [f64; 45] = [
    350.0, 400.0, 450.0, 500.0, 550.0, 600.0, 650.0, 700.0, 750.0, 800.0, 850.0, 900.0, 950.0,
    1000.0, 1050.0, 1100.0, 1150.0, 1200.0, 1250.0, 1300.0, 1350.0, 1400.0, 1450.0, 1500.0, 1550.0,
    1600.0, 1650.0, 1700.0, 1750.0, 1800.0, 1850.0, 1900.0, 1950.0, 2000.0, 2050.0, 2100.0, 2150.0,
    2200.0, 2250.0, 2300.0, 2350.0, 2400.0, 2450.0, 2500.0, 2600.0,
];

/// Hale & Querry (1973) water index (n, k ≥ 0) at λ.
pub fn water_index(lambda_nm: f64) -> Complex<f64> {
    static T: OnceLock<(Vec<f64>, Vec<f64>, Vec<f64>)> = OnceLock::new();
    let (wl, n, k) = T.get_or_init(|| {
        let t = Table::parse(
            "luts/data/refractive_index_water_ice_soot_nacl.csv",
            INDEX_CSV,
        )
        .expect("embedded index table is well formed");
        let wl: Vec<f64> = t
            .column("wavelength_um", None)
            .unwrap_or_default()
            .iter()
            .map(|w| w * 1e3)
            .collect();
        let n = t.column("n_water_HaleQuerry1973", None).unwrap_or_default();
        let k: Vec<f64> = t
            .column("k_water_HaleQuerry1973", None)
            .unwrap_or_default()
            .iter()
            .map(|v| v.abs())
            .collect();
        (wl, n, k)
    });
    Complex::new(interp(wl, n, lambda_nm), interp(wl, k, lambda_nm))
}

/// Droplet optics at one wavelength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DropletOptics {
    /// Mean extinction efficiency Q̄ext = ⟨Cext⟩/⟨πr²⟩.
    pub qext: f64,
    pub ssa: f64,
    pub g: f64,
    /// Mean extinction cross-section per droplet, µm².
    pub cext_um2: f64,
}

/// Radii of the size quadrature (midpoint rule over 0.02–4 r_eff): fine enough that the ripple structure of
/// single droplets averages out (with 120 radii the averages still jittered by ~1 % from one r_eff to the next).
pub const DROPLET_RADII: usize = 600;

/// Mie optics of the gamma distribution (r_eff, v_eff) at λ.
pub fn droplet_optics(reff_um: f64, veff: f64, lambda_nm: f64) -> DropletOptics {
    let nodes = gamma_nodes(reff_um, veff, DROPLET_RADII);
    let b = average(&nodes, lambda_nm * 1e-3, water_index(lambda_nm));
    let wsum: f64 = nodes.iter().map(|n| n.1).sum();
    let area: f64 = nodes.iter().map(|&(r, w)| PI * r * r * w).sum::<f64>() / wsum;
    DropletOptics {
        qext: b.cext_um2 / area,
        ssa: b.ssa(),
        g: b.g,
        cext_um2: b.cext_um2,
    }
}

/// Spectral cloud optics for one effective radius, tabulated at [`NODES_NM`].
#[derive(Debug, Clone, PartialEq)]
pub struct CloudOptics {
    pub effective_radius_um: f64,
    table: Vec<DropletOptics>,
}

/// Cloud properties at one wavelength.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CloudAt {
    /// Spectral optical depth δ(λ) = δ_eq25 · Q̄ext/2.
    pub tau: f64,
    pub ssa: f64,
    pub g: f64,
}

/// Effective radii (µm) of the droplet-optics cache: [`RADIUS_NODES`] nodes log-spaced over the configuration
/// range 2–40 µm (ratio 1.0126 between neighbours: the gamma-averaged extinction still oscillates with size
/// parameter, with a period of about 10 in x).
pub fn radius_node_um(j: usize) -> f64 {
    2.0 * 20f64.powf(j as f64 / (RADIUS_NODES - 1) as f64)
}
/// Number of effective-radius nodes of the droplet-optics cache.
pub const RADIUS_NODES: usize = 240;

/// Mie tables at the radius nodes, each computed once per process on first use.
fn node_table(j: usize) -> &'static [DropletOptics] {
    static T: [OnceLock<Vec<DropletOptics>>; RADIUS_NODES] =
        [const { OnceLock::new() }; RADIUS_NODES];
    T[j].get_or_init(|| {
        super::once_tables::par_map(&NODES_NM, |&l| droplet_optics(radius_node_um(j), VEFF, l))
    })
}

impl CloudOptics {
    /// Droplet optics for effective radius r (µm), from the process-wide cache: Mie tables at log-spaced radius
    /// nodes (computed once each), interpolated linearly in ln r (the gamma-averaged optics vary smoothly with
    /// r: the cache agrees with direct Mie within the size quadrature's own 0.7 % jitter between neighbouring
    /// radii, `tests/atmosphere_optics.rs`), so a fit or MCMC that moves r does not rerun Mie. Radii outside
    /// 2–40 µm are computed directly.
    pub fn new(effective_radius_um: f64) -> Self {
        let r = effective_radius_um;
        let (lo, hi) = (radius_node_um(0), radius_node_um(RADIUS_NODES - 1));
        if !(lo..=hi).contains(&r) {
            return Self::direct(r);
        }
        let x = (r / lo).ln() / (hi / lo).ln() * (RADIUS_NODES - 1) as f64;
        let j = (x.floor() as usize).min(RADIUS_NODES - 2);
        let w = x - j as f64;
        let (a, b) = (node_table(j), node_table(j + 1));
        let table = if w < 1e-12 {
            a.to_vec()
        } else {
            a.iter()
                .zip(b)
                .map(|(p, q)| DropletOptics {
                    qext: p.qext * (1.0 - w) + q.qext * w,
                    ssa: p.ssa * (1.0 - w) + q.ssa * w,
                    g: p.g * (1.0 - w) + q.g * w,
                    cext_um2: (p.cext_um2.ln() * (1.0 - w) + q.cext_um2.ln() * w).exp(),
                })
                .collect()
        };
        Self {
            effective_radius_um: r,
            table,
        }
    }

    /// Droplet optics for effective radius r (µm) by direct Lorenz–Mie at every wavelength node (no cache).
    pub fn direct(effective_radius_um: f64) -> Self {
        Self {
            effective_radius_um,
            table: NODES_NM
                .iter()
                .map(|&l| droplet_optics(effective_radius_um, VEFF, l))
                .collect(),
        }
    }

    /// The tabulated droplet optics at [`NODES_NM`].
    pub fn table(&self) -> &[DropletOptics] {
        &self.table
    }

    /// Optical depth, ssa and g of `cloud` at λ.
    pub fn at(&self, cloud: &CloudSection, lambda_nm: f64) -> CloudAt {
        let col = |f: fn(&DropletOptics) -> f64| {
            interp(
                &NODES_NM,
                &self.table.iter().map(f).collect::<Vec<_>>(),
                lambda_nm,
            )
        };
        let d = optical_depth_eq25(
            cloud.liquid_water_g_m3,
            cloud.thickness_km,
            cloud.effective_radius_um,
        );
        CloudAt {
            tau: d * col(|o| o.qext) / 2.0,
            ssa: col(|o| o.ssa).min(1.0),
            g: col(|o| o.g),
        }
    }
}

/// Eq. 24: direct transmittance of the slab, exp(−δ).
pub fn slab_transmittance_eq24(delta: f64) -> f64 {
    (-delta).exp()
}
