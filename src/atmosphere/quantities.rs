//! The per-wavelength atmosphere quantities every consumer (panel fit, sky dome, renderer, atmospheric
//! correction, importers) shares. Any atmosphere source — the embedded model or a MODTRAN/6S/libRadtran
//! importer — fills this one table (the key set of `chimes atmosphere`).
//!
//! Conventions (paper section 2.3, eqs. 11–13 and 19):
//! * `e_dir_ground_w_m2_um + e_dif_ground_w_m2_um` is Eg(0), the global irradiance on a horizontal
//!   black ground, gas absorption on the sun→ground path included (`t_gas_down`).
//! * `t_dir_up + t_dif_up` is the ground→sensor scattering transmittance τ = τdir + τdif of eq. 11;
//!   `t_gas_up` is the (effective) gas transmittance of the ground→sensor path.
//! * `path_radiance_w_m2_sr_um` is Lp, the at-sensor radiance for a black ground.
use crate::bands::BandSet;
use crate::error::{ChimesError, Result};
use crate::io::spectra_csv::SpectraTable;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::Path;

/// All atmosphere quantities on one wavelength grid. Every vector has the length of `wavelength_nm`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct AtmosphereSpectrum {
    /// Wavelengths, nm, strictly increasing.
    pub wavelength_nm: Vec<f64>,
    /// Top-of-atmosphere solar irradiance on a plane normal to the beam, W m⁻² µm⁻¹ (Earth–Sun distance applied).
    pub e_toa_w_m2_um: Vec<f64>,
    /// Direct (beam) scattering transmittance sun→ground, exp(−τ/μs).
    pub t_dir_down: Vec<f64>,
    /// Diffuse scattering transmittance sun→ground.
    pub t_dif_down: Vec<f64>,
    /// Direct scattering transmittance ground→sensor, exp(−τ_below_sensor/μv).
    pub t_dir_up: Vec<f64>,
    /// Diffuse scattering transmittance ground→sensor.
    pub t_dif_up: Vec<f64>,
    /// Spherical albedo of the atmosphere seen from the ground, s in eq. 11, with the gas absorption of the
    /// ground→scatterer→ground path included (6S's S is the scattering atmosphere's alone).
    pub spherical_albedo: Vec<f64>,
    /// At-sensor path radiance over a black ground, W m⁻² sr⁻¹ µm⁻¹.
    pub path_radiance_w_m2_sr_um: Vec<f64>,
    /// Direct irradiance on horizontal ground (black ground), W m⁻² µm⁻¹.
    pub e_dir_ground_w_m2_um: Vec<f64>,
    /// Diffuse sky irradiance on horizontal ground (black ground), W m⁻² µm⁻¹.
    pub e_dif_ground_w_m2_um: Vec<f64>,
    /// Gas transmittance sun→ground.
    pub t_gas_down: Vec<f64>,
    /// Gas transmittance ground→sensor.
    pub t_gas_up: Vec<f64>,
    /// Rayleigh vertical optical depth of the whole column.
    pub tau_rayleigh: Vec<f64>,
    /// Aerosol vertical optical depth of the whole column.
    pub tau_aerosol: Vec<f64>,
    /// Cloud optical depth δ (eq. 25).
    pub tau_cloud: Vec<f64>,
    /// Path reflectance ρu0 = ρo (eq. 19a): π Lp / (μs E0).
    pub rho_u0: Vec<f64>,
    /// Upwelled scattered reflectance for a unit-albedo background ρu1 (eq. 19b).
    pub rho_u1: Vec<f64>,
    /// Δρu = ρu1 − ρu0 (eq. 19c).
    pub delta_rho_u: Vec<f64>,
    /// Cosine of the solar zenith angle used.
    pub mu_sun: f64,
    /// Cosine of the view zenith angle used.
    pub mu_view: f64,
}

/// Names of the per-wavelength columns, in CSV order (units in the names).
pub const COLUMNS: [&str; 18] = [
    "wavelength_nm",
    "e_toa_w_m2_um",
    "t_dir_down",
    "t_dif_down",
    "t_dir_up",
    "t_dif_up",
    "spherical_albedo",
    "path_radiance_w_m2_sr_um",
    "e_dir_ground_w_m2_um",
    "e_dif_ground_w_m2_um",
    "t_gas_down",
    "t_gas_up",
    "tau_rayleigh",
    "tau_aerosol",
    "tau_cloud",
    "rho_u0",
    "rho_u1",
    "delta_rho_u",
];

impl AtmosphereSpectrum {
    /// Number of wavelengths.
    pub fn len(&self) -> usize {
        self.wavelength_nm.len()
    }
    /// True when no wavelength is held.
    pub fn is_empty(&self) -> bool {
        self.wavelength_nm.is_empty()
    }

    /// The columns as (name, values) pairs in [`COLUMNS`] order.
    pub fn columns(&self) -> Vec<(&'static str, &[f64])> {
        vec![
            ("wavelength_nm", &self.wavelength_nm),
            ("e_toa_w_m2_um", &self.e_toa_w_m2_um),
            ("t_dir_down", &self.t_dir_down),
            ("t_dif_down", &self.t_dif_down),
            ("t_dir_up", &self.t_dir_up),
            ("t_dif_up", &self.t_dif_up),
            ("spherical_albedo", &self.spherical_albedo),
            ("path_radiance_w_m2_sr_um", &self.path_radiance_w_m2_sr_um),
            ("e_dir_ground_w_m2_um", &self.e_dir_ground_w_m2_um),
            ("e_dif_ground_w_m2_um", &self.e_dif_ground_w_m2_um),
            ("t_gas_down", &self.t_gas_down),
            ("t_gas_up", &self.t_gas_up),
            ("tau_rayleigh", &self.tau_rayleigh),
            ("tau_aerosol", &self.tau_aerosol),
            ("tau_cloud", &self.tau_cloud),
            ("rho_u0", &self.rho_u0),
            ("rho_u1", &self.rho_u1),
            ("delta_rho_u", &self.delta_rho_u),
        ]
    }

    /// Check that every column has the grid's length, values are finite and the grid increases.
    pub fn validate(&self) -> Result<()> {
        let n = self.len();
        for (name, col) in self.columns() {
            if col.len() != n {
                return Err(ChimesError::invalid(
                    name,
                    format!("has {} values, wavelength grid has {n}", col.len()),
                ));
            }
            if let Some(i) = col.iter().position(|v| !v.is_finite()) {
                return Err(ChimesError::invalid(
                    name,
                    format!("non-finite value at {} nm", self.wavelength_nm[i]),
                ));
            }
        }
        if self.wavelength_nm.windows(2).any(|w| w[1] <= w[0]) {
            return Err(ChimesError::invalid(
                "wavelength_nm",
                "must be strictly increasing",
            ));
        }
        Ok(())
    }

    /// Global irradiance on a black horizontal ground Eg(0) = E_dir + E_dif at index `i`, W m⁻² µm⁻¹.
    pub fn e_global_black_w_m2_um(&self, i: usize) -> f64 {
        self.e_dir_ground_w_m2_um[i] + self.e_dif_ground_w_m2_um[i]
    }

    /// At-sensor radiance of a homogeneous Lambertian ground of reflectance ρ (eq. 11):
    /// Ls = Lp + τ Eg(0) ρ/π / (1 − sρ), τ = (τdir + τdif) · t_gas_up.
    pub fn radiance_lambertian_at(&self, i: usize, rho: f64) -> f64 {
        let tau_up = (self.t_dir_up[i] + self.t_dif_up[i]) * self.t_gas_up[i];
        self.path_radiance_w_m2_sr_um[i]
            + tau_up * self.e_global_black_w_m2_um(i) * rho
                / PI
                / (1.0 - self.spherical_albedo[i] * rho)
    }

    /// Eq. 11 over the whole grid for a reflectance spectrum on the same grid (or one value broadcast).
    pub fn radiance_lambertian(&self, rho: &[f64]) -> Result<Vec<f64>> {
        let n = self.len();
        if rho.len() != n && rho.len() != 1 {
            return Err(ChimesError::invalid(
                "reflectance",
                format!("{} values for {n} wavelengths", rho.len()),
            ));
        }
        Ok((0..n)
            .map(|i| self.radiance_lambertian_at(i, rho[if rho.len() == 1 { 0 } else { i }]))
            .collect())
    }

    /// At-sensor radiance of a small target ρt in a background ρb (eq. 13):
    /// Ls = Lp + τdir Eg(0) ρt/π / (1 − sρb) + τdif Eg(0) ρb/π / (1 − sρb).
    pub fn radiance_small_target_at(&self, i: usize, rho_target: f64, rho_background: f64) -> f64 {
        let g = self.t_gas_up[i] * self.e_global_black_w_m2_um(i)
            / PI
            / (1.0 - self.spherical_albedo[i] * rho_background);
        self.path_radiance_w_m2_sr_um[i]
            + g * (self.t_dir_up[i] * rho_target + self.t_dif_up[i] * rho_background)
    }
}

/// Name of the eq. 11 radiance column of a Lambertian ground of reflectance `rho` (CSV and Python).
pub fn lambertian_column(rho: f64) -> String {
    format!("radiance_rho_{rho}_w_m2_sr_um")
}

impl AtmosphereSpectrum {
    /// Build from the [`COLUMNS`] after `wavelength_nm`, in that order (the inverse of [`Self::columns`]).
    pub fn from_columns(
        wavelength_nm: Vec<f64>,
        columns: Vec<Vec<f64>>,
        mu_sun: f64,
        mu_view: f64,
    ) -> Result<Self> {
        if columns.len() != COLUMNS.len() - 1 {
            return Err(ChimesError::invalid(
                "columns",
                format!("{} given, {} expected", columns.len(), COLUMNS.len() - 1),
            ));
        }
        let mut it = columns.into_iter();
        let mut next = || it.next().unwrap_or_default();
        Ok(Self {
            wavelength_nm,
            e_toa_w_m2_um: next(),
            t_dir_down: next(),
            t_dif_down: next(),
            t_dir_up: next(),
            t_dif_up: next(),
            spherical_albedo: next(),
            path_radiance_w_m2_sr_um: next(),
            e_dir_ground_w_m2_um: next(),
            e_dif_ground_w_m2_um: next(),
            t_gas_down: next(),
            t_gas_up: next(),
            tau_rayleigh: next(),
            tau_aerosol: next(),
            tau_cloud: next(),
            rho_u0: next(),
            rho_u1: next(),
            delta_rho_u: next(),
            mu_sun,
            mu_view,
        })
    }

    /// CSV text: every [`COLUMNS`] key, then `radiance_rho_<v>_w_m2_sr_um` (eq. 11) for each Lambertian
    /// reflectance v. Read back with [`read_atmosphere_table`].
    pub fn to_csv_string(&self, lambertian: &[f64]) -> Result<String> {
        self.validate()?;
        let radiance: Vec<Vec<f64>> = lambertian
            .iter()
            .map(|&rho| {
                (0..self.len())
                    .map(|i| self.radiance_lambertian_at(i, rho))
                    .collect()
            })
            .collect();
        Ok(csv_text(self, lambertian, &radiance))
    }

    /// CSV text of the quantities convolved to `bands` (eq. 26, each column separately; `wavelength_nm` holds
    /// the band centres), and for each Lambertian reflectance v the convolved eq. 11 radiance
    /// `radiance_rho_<v>_w_m2_sr_um` (eq. 11 on this grid, then eq. 26: the band radiance a sensor measures).
    pub fn to_band_csv_string(&self, bands: &BandSet, lambertian: &[f64]) -> Result<String> {
        self.validate()?;
        let m = bands.matrix(&self.wavelength_nm)?;
        let cols = self
            .columns()
            .iter()
            .skip(1)
            .map(|(_, c)| m.apply_vec(c))
            .collect::<Result<Vec<_>>>()?;
        let band = Self::from_columns(bands.centres_nm(), cols, self.mu_sun, self.mu_view)?;
        let radiance = lambertian
            .iter()
            .map(|&rho| m.apply_vec(&self.radiance_lambertian(&[rho])?))
            .collect::<Result<Vec<_>>>()?;
        Ok(csv_text(&band, lambertian, &radiance))
    }
}

/// The CSV rows of [`AtmosphereSpectrum::to_csv_string`]: the [`COLUMNS`], then one radiance column per
/// Lambertian reflectance.
fn csv_text(spec: &AtmosphereSpectrum, lambertian: &[f64], radiance: &[Vec<f64>]) -> String {
    let cols = spec.columns();
    let names: Vec<String> = cols
        .iter()
        .map(|(n, _)| n.to_string())
        .chain(lambertian.iter().map(|&v| lambertian_column(v)))
        .collect();
    let mut s = names.join(",");
    s.push('\n');
    for i in 0..spec.len() {
        let mut row: Vec<String> = cols.iter().map(|(_, c)| format!("{:.9e}", c[i])).collect();
        row[0] = format!("{}", spec.wavelength_nm[i]);
        row.extend(radiance.iter().map(|r| format!("{:.9e}", r[i])));
        s.push_str(&row.join(","));
        s.push('\n');
    }
    s
}

/// Read an atmosphere quantity table written by [`AtmosphereSpectrum::to_csv_string`] (the [`COLUMNS`];
/// other columns are ignored); the cosines of the solar and view zenith angles are not columns and are given.
pub fn read_atmosphere_table(path: &Path, mu_sun: f64, mu_view: f64) -> Result<AtmosphereSpectrum> {
    let t = SpectraTable::read(path)?;
    let cols = COLUMNS[1..]
        .iter()
        .map(|name| t.column(name))
        .collect::<Result<Vec<_>>>()?;
    let atm = AtmosphereSpectrum::from_columns(t.wavelength_nm.clone(), cols, mu_sun, mu_view)?;
    atm.validate()
        .map_err(|e| ChimesError::format(path, "columns", e.to_string()))?;
    Ok(atm)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one() -> AtmosphereSpectrum {
        AtmosphereSpectrum {
            wavelength_nm: vec![550.0],
            e_toa_w_m2_um: vec![1850.0],
            t_dir_down: vec![0.8],
            t_dif_down: vec![0.1],
            t_dir_up: vec![0.95],
            t_dif_up: vec![0.03],
            spherical_albedo: vec![0.15],
            path_radiance_w_m2_sr_um: vec![10.0],
            e_dir_ground_w_m2_um: vec![1000.0],
            e_dif_ground_w_m2_um: vec![200.0],
            t_gas_down: vec![0.97],
            t_gas_up: vec![0.99],
            tau_rayleigh: vec![0.097],
            tau_aerosol: vec![0.2],
            tau_cloud: vec![0.0],
            rho_u0: vec![0.01],
            rho_u1: vec![0.02],
            delta_rho_u: vec![0.01],
            mu_sun: 0.79,
            mu_view: 1.0,
        }
    }

    #[test]
    fn small_target_equals_homogeneous_when_target_is_background() {
        let a = one();
        for rho in [0.0, 0.02, 0.5, 0.99] {
            let l11 = a.radiance_lambertian_at(0, rho);
            let l13 = a.radiance_small_target_at(0, rho, rho);
            assert!((l11 - l13).abs() < 1e-12 * l11.max(1.0), "{l11} {l13}");
        }
    }

    #[test]
    fn black_ground_gives_path_radiance() {
        let a = one();
        assert_eq!(a.radiance_lambertian_at(0, 0.0), 10.0);
    }

    #[test]
    fn hand_computed_eq11() {
        let a = one();
        // 10 + 0.98*0.99*1200*0.5/pi/(1-0.075)
        let expect = 10.0 + 0.98 * 0.99 * 1200.0 * 0.5 / PI / 0.925;
        assert!((a.radiance_lambertian_at(0, 0.5) - expect).abs() < 1e-10);
    }

    #[test]
    fn validate_catches_length_mismatch() {
        let mut a = one();
        a.rho_u1.push(1.0);
        assert!(a.validate().is_err());
    }
}
