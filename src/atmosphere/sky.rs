//! Downwelling sky radiance at the ground on a zenith × azimuth grid, with the Rayleigh degree of polarisation
//! (paper section 5.1: the sky dome the renderer samples as an environment map).
//!
//! Radiance: the discrete-ordinate solution (`chimes-rt`, all Fourier modes) of the same layered atmosphere as
//! [`super::model`], black ground, at the ground level for downward directions, on the coarse scattering grid;
//! interpolated to the output grid as a fraction of the extinguished beam, scaled by E0 and the gas
//! transmittance of the diffuse downward path (as `e_dif_ground_w_m2_um`). Consistency: ∫ L cos θ dΩ equals
//! the diffuse irradiance `e_dif_ground_w_m2_um` (tested).
//!
//! Degree of polarisation: single-scattering Rayleigh with depolarisation ρn,
//! DOP(Θ) = (1 − ρn) sin²Θ / ((1 + ρn) + (1 − ρn) cos²Θ), Θ the angle between the sun and the sky direction,
//! multiplied by the Rayleigh share of the scattering optical depth (aerosol and cloud scattering taken as
//! unpolarised). As in CHIMES, this is a Rayleigh model on the dome, not a vector RT result.
use super::AtmosphereConfig;
use super::model::{AtmosphereModel, same_structure};
use super::rayleigh;
use crate::error::{ChimesError, Result};
use chimes_rt::{OutputMode, Problem, Solver};
use rayon::prelude::*;

/// The sky dome: `radiance_w_m2_sr_um[(w * nz + iz) * na + ia]`, same layout for `dop`.
#[derive(Debug, Clone, PartialEq)]
pub struct SkyDome {
    pub wavelength_nm: Vec<f64>,
    /// View zenith angles of the sky directions, degrees (0 = zenith, < 90).
    pub zenith_deg: Vec<f64>,
    /// Azimuths of the sky directions (where the light comes from), degrees clockwise from north.
    pub azimuth_deg: Vec<f64>,
    pub radiance_w_m2_sr_um: Vec<f64>,
    pub dop: Vec<f64>,
    /// Solar zenith and azimuth used, degrees.
    pub sun_zenith_deg: f64,
    pub sun_azimuth_deg: f64,
}

impl SkyDome {
    /// Index into the flat arrays.
    pub fn index(&self, w: usize, iz: usize, ia: usize) -> usize {
        (w * self.zenith_deg.len() + iz) * self.azimuth_deg.len() + ia
    }
}

/// Rayleigh single-scattering degree of polarisation at scattering angle Θ (radians).
pub fn rayleigh_dop(theta_rad: f64, depolarisation: f64) -> f64 {
    let c2 = theta_rad.cos().powi(2);
    (1.0 - depolarisation) * (1.0 - c2) / ((1.0 + depolarisation) + (1.0 - depolarisation) * c2)
}

/// The downwelling sky at the sensor level (the top of the air column below the sensor), for the
/// `volumetric` render mode, which scatters that column itself and so must be lit at its top by the sky
/// without the column's own diffuse light (paper section 5.2).
///
/// For a Lambertian ground of albedo ρ under an atmosphere of spherical albedo s the 1-D solution is exactly
/// `black + white_minus_black · (1 − s)ρ/(1 − sρ)`: the light the ground reflects is isotropic whatever ρ,
/// and only its amount, ρE/(1 − sρ), depends on ρ (at ρ = 1 it is E/(1 − s)).
#[derive(Debug, Clone, PartialEq)]
pub struct SensorLevelSky {
    /// Black ground: sun and sky light scattered by the air above the sensor.
    pub black: SkyDome,
    /// L(ρ = 1) − L(ρ = 0): the extra downwelling radiance over a white ground.
    pub white_minus_black: SkyDome,
}

/// Where in the column a dome is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum DomeLevel {
    Ground,
    Sensor,
}

/// Per coarse node: wavelength, radiance per unit fbeam / (1 − t_dir) on the dome, Rayleigh share.
type DomeNodes = Vec<(f64, Vec<f64>, f64)>;

impl AtmosphereModel {
    /// Downwelling sky radiance at the ground for the directions `zenith_deg` × `azimuth_deg` on the model's
    /// output grid.
    pub fn sky_dome(
        &self,
        cfg: &AtmosphereConfig,
        zenith_deg: &[f64],
        azimuth_deg: &[f64],
    ) -> Result<SkyDome> {
        if !same_structure(&self.cfg, cfg) {
            return AtmosphereModel::new(cfg)?.sky_dome(cfg, zenith_deg, azimuth_deg);
        }
        check_grid(cfg, zenith_deg, azimuth_deg)?;
        let state = super::model::State::new(self, cfg)?;
        let [black] = self.dome_nodes(
            &state,
            cfg,
            zenith_deg,
            azimuth_deg,
            DomeLevel::Ground,
            [0.0],
        )?;
        let tg = self.bins.transmittance(&state.diffuse_gas_path());
        self.assemble_dome(&state, cfg, &black, &tg, zenith_deg, azimuth_deg)
    }

    /// Downwelling sky radiance at the sensor level, black ground and its white-ground increment
    /// ([`SensorLevelSky`]). Gas: the black part along sun → h → sensor (h the scattering centroid of the air
    /// above the sensor, diffusivity factor below h), the increment along the diffuse path to the ground and
    /// back up to the sensor (diffusivity factor).
    pub fn sky_dome_at_sensor(
        &self,
        cfg: &AtmosphereConfig,
        zenith_deg: &[f64],
        azimuth_deg: &[f64],
    ) -> Result<SensorLevelSky> {
        if !same_structure(&self.cfg, cfg) {
            return AtmosphereModel::new(cfg)?.sky_dome_at_sensor(cfg, zenith_deg, azimuth_deg);
        }
        check_grid(cfg, zenith_deg, azimuth_deg)?;
        let state = super::model::State::new(self, cfg)?;
        let [black, white] = self.dome_nodes(
            &state,
            cfg,
            zenith_deg,
            azimuth_deg,
            DomeLevel::Sensor,
            [0.0, 1.0],
        )?;
        let increment: DomeNodes = black
            .iter()
            .zip(&white)
            .map(|(b, w)| {
                let v =
                    w.1.iter()
                        .zip(&b.1)
                        .map(|(x, y)| (x - y).max(0.0))
                        .collect();
                (b.0, v, b.2)
            })
            .collect();
        let lv = &state.levels;
        let (nl, zs) = (lv.n_layers(), lv.z_km[lv.sensor]);
        let h = state
            .optics(1000.0, 0)
            .scattering_centroid_km(lv, lv.sensor, nl)
            .max(zs);
        let above = state.gas_path(&[
            (h, lv.z_km[nl], 1.0 / state.mu_s),
            (zs, h, super::model::DIFFUSIVITY),
        ]);
        let coupled = state.diffuse_gas_path().add(
            &state.gas.segment(lv.z_km[0], zs),
            super::model::DIFFUSIVITY,
        );
        let (tg_above, tg_coupled) = (
            self.bins.transmittance(&above),
            self.bins.transmittance(&coupled),
        );
        Ok(SensorLevelSky {
            black: self.assemble_dome(&state, cfg, &black, &tg_above, zenith_deg, azimuth_deg)?,
            white_minus_black: self.assemble_dome(
                &state,
                cfg,
                &increment,
                &tg_coupled,
                zenith_deg,
                azimuth_deg,
            )?,
        })
    }

    /// The discrete-ordinate dome (all Fourier modes) at each coarse scattering node, at `level`, over
    /// Lambertian grounds of the given albedos — one solve per node for all of them
    /// ([`Solver::solve_albedos`]: only the mode-0 boundary solve depends on the ground).
    fn dome_nodes<const N: usize>(
        &self,
        state: &super::model::State<'_>,
        cfg: &AtmosphereConfig,
        zenith_deg: &[f64],
        azimuth_deg: &[f64],
        level: DomeLevel,
        albedos: [f64; N],
    ) -> Result<[DomeNodes; N]> {
        let nodes = state.coarse_nodes(cfg);
        let nl = state.levels.n_layers();
        let top_of_level = match level {
            DomeLevel::Ground => 0,
            DomeLevel::Sensor => state.levels.sensor,
        };
        let umu: Vec<f64> = zenith_deg
            .iter()
            .map(|z| -z.to_radians().cos().max(1e-6))
            .collect();
        let phi: Vec<f64> = azimuth_deg.iter().map(|a| a + 180.0).collect();
        let (nz, na) = (zenith_deg.len(), azimuth_deg.len());
        let per_node = nodes
            .par_iter()
            .map_init(
                Solver::new,
                |solver, &l| -> Result<(f64, Vec<Vec<f64>>, f64)> {
                    let opt = state.optics(l, state.nmom);
                    let tau = opt.tau_between(0, nl);
                    let p = Problem {
                        layers: opt.solver_layers(state.nmom),
                        nstr: cfg.solver.streams.max(16),
                        nmom: None,
                        umu0: state.mu_s,
                        phi0_deg: state.phi0_deg,
                        fbeam: 1.0,
                        fisot: 0.0,
                        albedo: albedos[0],
                        utau: vec![opt.tau_between(top_of_level, nl)],
                        umu: umu.clone(),
                        phi_deg: phi.clone(),
                        mode: OutputMode::Full,
                    };
                    let ext = (1.0 - (-tau / state.mu_s).exp()).max(1e-12);
                    let domes = solver
                        .solve_albedos(&p, &albedos)?
                        .iter()
                        .map(|sol| {
                            (0..nz)
                                .flat_map(|iz| (0..na).map(move |ia| sol.uu[iz][0][ia] / ext))
                                .collect()
                        })
                        .collect();
                    let r: f64 = opt.tau_rayleigh.iter().sum();
                    let a: f64 = opt.tau_aerosol.iter().sum::<f64>() * opt.aerosol.ssa;
                    let c: f64 = opt.tau_cloud.iter().sum::<f64>() * opt.cloud.ssa;
                    let rayleigh_share = if r + a + c > 0.0 {
                        r / (r + a + c)
                    } else {
                        0.0
                    };
                    Ok((l, domes, rayleigh_share))
                },
            )
            .collect::<Result<Vec<_>>>()?;
        let mut out: [DomeNodes; N] = std::array::from_fn(|_| Vec::with_capacity(per_node.len()));
        for (l, domes, f) in per_node {
            for (o, d) in out.iter_mut().zip(domes) {
                o.push((l, d, f));
            }
        }
        Ok(out)
    }

    /// Interpolate the node domes to the output grid, scaled by E0, the extinguished beam and the gas
    /// transmittance `tg`, with the Rayleigh degree of polarisation.
    fn assemble_dome(
        &self,
        state: &super::model::State<'_>,
        cfg: &AtmosphereConfig,
        solved: &DomeNodes,
        tg: &[f64],
        zenith_deg: &[f64],
        azimuth_deg: &[f64],
    ) -> Result<SkyDome> {
        let (sza, saa) = cfg.solar_angles_deg()?;
        let nl = state.levels.n_layers();
        let (nz, na) = (zenith_deg.len(), azimuth_deg.len());
        let grid = &self.grid_nm;
        let mut rad = Vec::with_capacity(grid.len() * nz * na);
        let mut dop = Vec::with_capacity(grid.len() * nz * na);
        let sun = (sza.to_radians(), saa.to_radians());
        let sun_dir = [
            sun.0.sin() * sun.1.sin(),
            sun.0.sin() * sun.1.cos(),
            sun.0.cos(),
        ];
        for (i, &l) in grid.iter().enumerate() {
            let (a, b) = if solved.len() == 1 {
                (&solved[0], &solved[0])
            } else {
                let k = solved
                    .partition_point(|n| n.0 <= l)
                    .clamp(1, solved.len() - 1);
                (&solved[k - 1], &solved[k])
            };
            let w = if b.0 > a.0 {
                ((l - a.0) / (b.0 - a.0)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let tau = state.optics(l, 0).tau_between(0, nl);
            let scale = self.e_toa[i] * (1.0 - (-tau / state.mu_s).exp()) * tg[i];
            let rho_n = rayleigh::depolarisation_ratio(l * 1e-3, cfg.atmosphere.co2_ppm * 1e-6);
            let f_r = a.2 * (1.0 - w) + b.2 * w;
            for (iz, z) in zenith_deg.iter().enumerate() {
                for (ia, az) in azimuth_deg.iter().enumerate() {
                    let j = iz * na + ia;
                    rad.push(scale * (a.1[j] * (1.0 - w) + b.1[j] * w));
                    let (zr, ar) = (z.to_radians(), az.to_radians());
                    let d = [zr.sin() * ar.sin(), zr.sin() * ar.cos(), zr.cos()];
                    let cos_t = (d[0] * sun_dir[0] + d[1] * sun_dir[1] + d[2] * sun_dir[2])
                        .clamp(-1.0, 1.0);
                    dop.push(f_r * rayleigh_dop(cos_t.acos(), rho_n));
                }
            }
        }
        Ok(SkyDome {
            wavelength_nm: grid.clone(),
            zenith_deg: zenith_deg.to_vec(),
            azimuth_deg: azimuth_deg.to_vec(),
            radiance_w_m2_sr_um: rad,
            dop,
            sun_zenith_deg: sza,
            sun_azimuth_deg: saa,
        })
    }
}

/// The dome grid must be non-empty with zeniths in [0, 90); the config valid.
fn check_grid(cfg: &AtmosphereConfig, zenith_deg: &[f64], azimuth_deg: &[f64]) -> Result<()> {
    cfg.validate()?;
    if zenith_deg.is_empty() || azimuth_deg.is_empty() {
        return Err(ChimesError::invalid(
            "sky grid",
            "needs at least one zenith and one azimuth",
        ));
    }
    if let Some(z) = zenith_deg.iter().find(|z| !(0.0..90.0).contains(*z)) {
        return Err(ChimesError::invalid(
            "sky zenith",
            format!("{z} deg is outside [0, 90)"),
        ));
    }
    Ok(())
}
