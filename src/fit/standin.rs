//! An analytic stand-in atmosphere for testing the fit machinery (solvers, identifiability, LUT) quickly
//! and independently of the embedded radiative transfer. **Not physics for fitting real data.**
//!
//! Smooth closed forms: a 5778 K blackbody sun, Rayleigh τ ∝ λ^-4.05, an Ångström aerosol, Gaussian
//! water-vapour bands, and a grey cloud slab whose optical depth is eq. 25,
//! δ = 3 Cw R / (2 ρ r) (Cw g m⁻³, R km, r µm, ρ = 10⁶ g m⁻³), attenuating as eq. 24, τ = exp(−δ).
//! Cw and R enter almost only through δ; the only other R dependence is the Rayleigh layer between cloud
//! top and sensor — so (Cw, R) is nearly degenerate, as in the paper's search.
use super::forward::AtmosphereSource;
use crate::atmosphere::AtmosphereSpectrum;
use crate::atmosphere::config::optical_depth_eq25;
use crate::error::{ChimesError, Result};
use std::f64::consts::PI;

/// Parameter names the stand-in understands, with their default (Selene-like) values.
pub const STANDIN_PARAMS: [(&str, f64); 8] = [
    ("cloud.liquid_water_g_m3", 0.22),
    ("cloud.thickness_km", 0.024),
    ("cloud.effective_radius_um", 8.33),
    ("cloud.base_km", 0.61),
    ("aerosol.aot550", 0.1),
    ("atmosphere.water_vapour_g_cm2", 1.5),
    ("geometry.solar_zenith_deg", 37.5),
    ("geometry.sensor_altitude_km", 0.944),
];

/// Virtual parameter: cloud optical depth δ (eq. 25); setting it sets Cw at the current R and r.
const OPTICAL_DEPTH: &str = "cloud.optical_depth";

/// The analytic stand-in atmosphere on a given wavelength grid.
#[derive(Debug, Clone)]
pub struct StandInAtmosphere {
    wavelength_nm: Vec<f64>,
    values: Vec<f64>,
}

impl StandInAtmosphere {
    /// Stand-in on `wavelength_nm` with the default values of [`STANDIN_PARAMS`].
    pub fn new(wavelength_nm: Vec<f64>) -> Result<Self> {
        if wavelength_nm.is_empty() || wavelength_nm.windows(2).any(|w| w[1] <= w[0]) {
            return Err(ChimesError::invalid(
                "wavelength_nm",
                "must be non-empty and strictly increasing",
            ));
        }
        Ok(Self {
            wavelength_nm,
            values: STANDIN_PARAMS.iter().map(|p| p.1).collect(),
        })
    }

    /// Stand-in on the grid of `cfg` with every stand-in parameter `cfg` defines taken from it.
    pub fn from_config(cfg: &crate::atmosphere::AtmosphereConfig) -> Result<Self> {
        let mut s = Self::new(cfg.spectral.grid_nm())?;
        for (name, _) in STANDIN_PARAMS {
            if let Ok(v) = cfg.get_param(name) {
                s.set_param(name, v)?;
            }
        }
        Ok(s)
    }

    /// Stand-in on a regular grid `start_nm..=end_nm` every `step_nm`.
    pub fn regular(start_nm: f64, end_nm: f64, step_nm: f64) -> Result<Self> {
        if !(step_nm > 0.0 && end_nm > start_nm) {
            return Err(ChimesError::invalid(
                "spectral",
                "need end_nm > start_nm and step_nm > 0",
            ));
        }
        let n = ((end_nm - start_nm) / step_nm).round() as usize + 1;
        Self::new((0..n).map(|i| start_nm + i as f64 * step_nm).collect())
    }

    fn index(name: &str) -> Result<usize> {
        STANDIN_PARAMS
            .iter()
            .position(|p| p.0 == name)
            .ok_or_else(|| {
                let known: Vec<&str> = STANDIN_PARAMS.iter().map(|p| p.0).collect();
                ChimesError::invalid(
                    name,
                    format!("not a stand-in parameter (known: {})", known.join(", ")),
                )
            })
    }

    /// Set a fixed value by dotted name.
    pub fn set_param(&mut self, name: &str, value: f64) -> Result<()> {
        let i = Self::index(name)?;
        if !value.is_finite() {
            return Err(ChimesError::invalid(name, "must be finite"));
        }
        self.values[i] = value;
        Ok(())
    }

    /// Compute the quantities for the full parameter vector `v` (in [`STANDIN_PARAMS`] order).
    fn compute(&self, v: &[f64]) -> Result<AtmosphereSpectrum> {
        let (cw, r_km, reff, base_km, aot, wv, sza, h_sensor) =
            (v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7]);
        if cw < 0.0 || r_km < 0.0 || reff <= 0.0 || aot < 0.0 || wv < 0.0 {
            return Err(ChimesError::invalid(
                "stand-in atmosphere",
                "negative cloud, aerosol or water amount",
            ));
        }
        let mu_s = sza.to_radians().cos();
        let delta = optical_depth_eq25(cw, r_km, reff);
        // Fractions of the Rayleigh (8 km) and aerosol (2 km) columns below the sensor and between
        // cloud top and sensor (the only place R acts outside δ).
        let below = |h: f64, scale: f64| 1.0 - (-h / scale).exp();
        let f_r_sensor = below(h_sensor, 8.0);
        let f_a_sensor = below(h_sensor, 2.0);
        let top = (base_km + r_km).min(h_sensor);
        let f_r_above_cloud = (f_r_sensor - below(top, 8.0)).max(0.0);
        let (g_cloud, backscatter_r, backscatter_a) = (0.86, 0.5, 0.2);
        let backscatter_c = 0.5 * (1.0 - g_cloud);
        let n = self.wavelength_nm.len();
        let mut a = AtmosphereSpectrum {
            wavelength_nm: self.wavelength_nm.clone(),
            mu_sun: mu_s,
            mu_view: 1.0,
            ..Default::default()
        };
        for &lam in &self.wavelength_nm {
            let lam_um = lam * 1e-3;
            let e0 = blackbody_sun_w_m2_um(lam);
            let tau_r = 0.008569
                * lam_um.powf(-4.0)
                * (1.0 + 0.0113 * lam_um.powi(-2) + 0.00013 * lam_um.powi(-4));
            let tau_a = aot * (lam / 550.0).powf(-1.3);
            let k_wv = water_band_absorption(lam);
            let t_gas_down = (-wv * k_wv / mu_s).exp();
            let t_gas_up = (-wv * k_wv * f_a_sensor).exp();
            let ext_down = tau_r + tau_a + delta;
            let sca_down = backscatter_r * tau_r + backscatter_a * tau_a + backscatter_c * delta;
            let t_dir_down = (-ext_down / mu_s).exp();
            let t_dif_down = ((-sca_down / mu_s).exp() - t_dir_down).max(0.0);
            let ext_up = f_r_sensor * tau_r + f_a_sensor * tau_a + delta;
            let sca_up = backscatter_r * f_r_sensor * tau_r
                + backscatter_a * f_a_sensor * tau_a
                + backscatter_c * delta;
            let t_dir_up = (-ext_up).exp();
            let t_dif_up = ((-sca_up).exp() - t_dir_up).max(0.0);
            let x = sca_down;
            let s = 0.9 * x / (1.0 + x);
            // Path reflectance: backscatter of the column below the sensor, plus the Rayleigh layer
            // above the cloud lit by the cloud's reflection.
            let rc = backscatter_c * delta / (1.0 + backscatter_c * delta);
            let rho_path = 0.5
                * (1.0
                    - (-(backscatter_r * f_r_sensor * tau_r + backscatter_a * f_a_sensor * tau_a))
                        .exp())
                + rc * t_gas_up
                + 0.75 * tau_r * f_r_above_cloud * (1.0 + 2.0 * rc);
            // Scattered light crosses the absorbing column too: saturated bands go dark for every panel.
            let lp = e0 * mu_s / PI * rho_path * t_gas_down * t_gas_up;
            let e_dir = e0 * mu_s * t_dir_down * t_gas_down;
            let e_dif = e0 * mu_s * t_dif_down * t_gas_down;
            a.e_toa_w_m2_um.push(e0);
            a.t_dir_down.push(t_dir_down);
            a.t_dif_down.push(t_dif_down);
            a.t_dir_up.push(t_dir_up);
            a.t_dif_up.push(t_dif_up);
            a.spherical_albedo.push(s);
            a.path_radiance_w_m2_sr_um.push(lp);
            a.e_dir_ground_w_m2_um.push(e_dir);
            a.e_dif_ground_w_m2_um.push(e_dif);
            a.t_gas_down.push(t_gas_down);
            a.t_gas_up.push(t_gas_up);
            a.tau_rayleigh.push(tau_r);
            a.tau_aerosol.push(tau_a);
            a.tau_cloud.push(delta);
            a.rho_u0.push(rho_path);
        }
        for i in 0..n {
            let rho_u1 = PI * a.radiance_lambertian_at(i, 1.0) / (mu_s * a.e_toa_w_m2_um[i]);
            a.rho_u1.push(rho_u1);
            a.delta_rho_u.push(rho_u1 - a.rho_u0[i]);
        }
        Ok(a)
    }
}

/// Planck 5778 K sun at 1 AU, W m⁻² µm⁻¹.
fn blackbody_sun_w_m2_um(lam_nm: f64) -> f64 {
    const H: f64 = 6.626_070_15e-34;
    const C: f64 = 2.997_924_58e8;
    const K: f64 = 1.380_649e-23;
    let l = lam_nm * 1e-9;
    let b = 2.0 * H * C * C / l.powi(5) / ((H * C / (l * K * 5778.0)).exp() - 1.0); // W m⁻² sr⁻¹ m⁻¹
    let solid = (6.957e8_f64 / 1.495_978_707e11).powi(2) * PI;
    b * solid * 1e-6
}

/// Water-vapour absorption coefficient per g cm⁻² (Gaussian bands at 720, 820, 940, 1130, 1380, 1870, 2700 nm).
fn water_band_absorption(lam_nm: f64) -> f64 {
    const BANDS: [(f64, f64, f64); 7] = [
        (720.0, 8.0, 0.02),
        (820.0, 10.0, 0.03),
        (940.0, 25.0, 0.25),
        (1130.0, 30.0, 0.4),
        (1380.0, 60.0, 3.0),
        (1870.0, 70.0, 3.0),
        (2700.0, 150.0, 5.0),
    ];
    BANDS
        .iter()
        .map(|&(c, w, k)| k * (-((lam_nm - c) / w).powi(2)).exp())
        .sum()
}

impl AtmosphereSource for StandInAtmosphere {
    fn name(&self) -> &str {
        "standin"
    }
    fn parameter_names(&self) -> Vec<String> {
        STANDIN_PARAMS
            .iter()
            .map(|(n, _)| n.to_string())
            .chain([OPTICAL_DEPTH.to_string()])
            .collect()
    }
    fn spectrum(&self, params: &[(String, f64)]) -> Result<AtmosphereSpectrum> {
        let mut v = self.values.clone();
        let mut delta = None;
        for (name, x) in params {
            let x = *x;
            if name == OPTICAL_DEPTH {
                delta = Some(x);
            } else {
                v[Self::index(name)?] = x;
            }
        }
        // δ last, so that Cw = δ / δ(Cw = 1) uses the R and r of this evaluation.
        if let Some(d) = delta {
            let unit = optical_depth_eq25(1.0, v[1], v[2]);
            if unit <= 0.0 {
                return Err(ChimesError::invalid(
                    OPTICAL_DEPTH,
                    "needs cloud.thickness_km > 0",
                ));
            }
            v[0] = d / unit;
        }
        self.compute(&v)
    }
    fn get_param(&self, name: &str) -> Result<f64> {
        if name == OPTICAL_DEPTH {
            return Ok(optical_depth_eq25(
                self.values[0],
                self.values[1],
                self.values[2],
            ));
        }
        Ok(self.values[Self::index(name)?])
    }
    fn wavelength_nm(&self) -> Result<Vec<f64>> {
        Ok(self.wavelength_nm.clone())
    }
    fn describe(&self) -> String {
        format!(
            "analytic stand-in atmosphere (test only), {} wavelengths",
            self.wavelength_nm.len()
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eq25_paper_values() {
        // Cw = 0.22 g/m³, R = 0.024 km, r = 8.33 µm: δ = 3·0.22·24 / (2·1e6·8.33e-6) = 0.9508.
        let d = optical_depth_eq25(0.22, 0.024, 8.33);
        assert!((d - 3.0 * 0.22 * 24.0 / (2.0 * 8.33)).abs() < 1e-12);
        assert!((d - 0.9508).abs() < 1e-4);
    }

    #[test]
    fn sun_irradiance_order_of_magnitude() {
        // A 5778 K blackbody at 1 AU: π B (R☉/AU)² ≈ 1792 W m⁻² µm⁻¹ at 500 nm (hand-computed), σT⁴(R☉/AU)² ≈ 1361 W m⁻² total.
        let e = blackbody_sun_w_m2_um(500.0);
        assert!((e - 1792.0).abs() < 2.0, "{e}");
        let total: f64 = (100..20000)
            .map(|l| blackbody_sun_w_m2_um(l as f64) * 1e-3)
            .sum();
        assert!((total - 1361.0).abs() < 30.0, "{total}");
    }

    #[test]
    fn thicker_cloud_darkens_ground() {
        let s = StandInAtmosphere::regular(400.0, 2500.0, 10.0).unwrap();
        let cw = |v: f64| vec![("cloud.liquid_water_g_m3".to_string(), v)];
        let thin = s.spectrum(&cw(0.01)).unwrap();
        let thick = s.spectrum(&cw(0.25)).unwrap();
        thin.validate().unwrap();
        assert!(thick.e_dir_ground_w_m2_um[10] < thin.e_dir_ground_w_m2_um[10]);
        assert!(thick.path_radiance_w_m2_sr_um[10] > thin.path_radiance_w_m2_sr_um[10]);
    }
}
