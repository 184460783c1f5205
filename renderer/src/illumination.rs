//! Terrain illumination terms per DEM sample (paper section 3.1: what the 1-D model cannot give): the
//! direct-beam factor V·cos i (cast shadow V from a shadow ray towards the sun, local incidence angle i on
//! the triangle hit) and the sky-view factor (cosine-weighted fraction of the local hemisphere that sees
//! the sky), each averaged over stratified points of the sample's ground footprint seen from nadir — the
//! same quantities the renderer's auxiliary layers report for an orthographic view, computed without the
//! spectral transport. Used by atmospheric correction over terrain.
use crate::RenderError;
use crate::accel::{Accel, offset_origin};
use crate::mesh::{HeightField, Mesh};
use crate::sampling::{Frame, cosine_hemisphere, mix_seed};
use crate::sky::{SkyDome, direction_from_angles};
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;

/// Illumination geometry of every DEM sample (row-major, as the DEM).
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainIllumination {
    /// Mean of V·max(cos i, 0): multiply by the beam irradiance on a plane normal to the sun.
    pub direct_factor: Vec<f64>,
    /// Mean sky-view factor (1 on open flat ground).
    pub sky_view: Vec<f64>,
    /// Sky irradiance on the local surface over the dome's irradiance on open flat ground,
    /// ∫visible L cos θ_local dω / ∫ L cos θ dω, with the dome's band-mean radiance (equals `sky_view`
    /// without a dome): the anisotropic sky's share, larger than F on slopes facing the sun's aureole.
    pub sky_factor: Vec<f64>,
}

/// Compute the terms with `samples` stratified footprint points per DEM sample (a square number is best).
pub fn terrain_illumination(
    dem: &HeightField,
    sun_zenith_deg: f64,
    sun_azimuth_deg: f64,
    sky: Option<&SkyDome>,
    samples: u32,
    seed: u64,
) -> Result<TerrainIllumination, RenderError> {
    dem.validate()?;
    if !(0.0..90.0).contains(&sun_zenith_deg) {
        return Err(RenderError::invalid(
            "sun_zenith_deg",
            format!("{sun_zenith_deg} must be in [0, 90)"),
        ));
    }
    let n = samples.max(1) as usize;
    let z0 = dem.min_height_m();
    let accel = Accel::build(&Mesh::terrain(dem, z0));
    let top = accel.bounds.1.z + 10.0;
    let sun = direction_from_angles(sun_zenith_deg, sun_azimuth_deg);
    let side = (n as f64).sqrt().ceil() as usize;
    let rows: Vec<[Vec<f64>; 3]> = (0..dem.ny)
        .into_par_iter()
        .map(|r| {
            let mut direct = Vec::with_capacity(dem.nx);
            let mut svf = Vec::with_capacity(dem.nx);
            let mut dome = Vec::with_capacity(dem.nx);
            for c in 0..dem.nx {
                let mut rng =
                    Xoshiro256PlusPlus::seed_from_u64(mix_seed(seed, (r * dem.nx + c) as u64));
                let (x, y) = dem.sample_xy(r, c);
                let (mut d_sum, mut s_sum, mut k_sum, mut hits) = (0.0, 0.0, 0.0, 0usize);
                for k in 0..n {
                    let (i, j) = (k % side, k / side);
                    let u = (i as f64 + rng.random::<f64>()) / side as f64 - 0.5;
                    let v = (j as f64 + rng.random::<f64>()) / side as f64 - 0.5;
                    let o = DVec3::new(x + u * dem.gsd_m, y + v * dem.gsd_m, top);
                    let Some(hit) = accel.closest(o, DVec3::NEG_Z, f64::INFINITY) else {
                        continue;
                    };
                    hits += 1;
                    let origin = offset_origin(hit.point, hit.normal);
                    let cos_i = hit.normal.dot(sun);
                    if cos_i > 0.0 && accel.unoccluded(origin, sun, f64::INFINITY) {
                        d_sum += cos_i;
                    }
                    let frame = Frame::from_normal(hit.normal);
                    let d = frame.to_world(cosine_hemisphere(rng.random(), rng.random()));
                    let seen = d.z > 0.0 && accel.unoccluded(origin, d, f64::INFINITY);
                    if seen {
                        s_sum += 1.0;
                    }
                    match sky {
                        // Directions drawn ∝ L cos θ (horizontal): the weight cos θ_local / cos θ
                        // averages to the dome-weighted local irradiance ratio.
                        Some(dome) => {
                            let (w, _, _) = dome.sample([rng.random(), rng.random(), rng.random()]);
                            let cl = w.dot(hit.normal);
                            if cl > 0.0 && w.z > 0.0 && accel.unoccluded(origin, w, f64::INFINITY) {
                                k_sum += cl / w.z;
                            }
                        }
                        None if seen => k_sum += 1.0,
                        None => {}
                    }
                }
                let h = hits.max(1) as f64;
                direct.push(d_sum / h);
                svf.push(s_sum / h);
                dome.push(k_sum / h);
            }
            [direct, svf, dome]
        })
        .collect();
    let mut out = TerrainIllumination {
        direct_factor: Vec::with_capacity(dem.nx * dem.ny),
        sky_view: Vec::with_capacity(dem.nx * dem.ny),
        sky_factor: Vec::with_capacity(dem.nx * dem.ny),
    };
    for [d, s, k] in rows {
        out.direct_factor.extend(d);
        out.sky_view.extend(s);
        out.sky_factor.extend(k);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_ground_sees_the_sky_and_the_sun_at_its_zenith_cosine() {
        let dem = HeightField::flat(6, 5, 2.0, 30.0);
        let t = terrain_illumination(&dem, 40.0, 120.0, None, 4, 1).unwrap();
        let mu = 40f64.to_radians().cos();
        assert!(t.direct_factor.iter().all(|d| (d - mu).abs() < 1e-5));
        assert!(t.sky_view.iter().all(|s| *s == 1.0));
    }

    #[test]
    fn uniform_slope_has_the_analytic_incidence_and_sky_view() {
        // A plane rising to the east at slope angle β faces west: cos i = n·s with n = (−sin β, 0, cos β);
        // the cosine-weighted fraction of its local hemisphere above the horizon is (1 + cos β)/2.
        let (nx, ny, gsd) = (40, 40, 1.0);
        let beta = 20f64.to_radians();
        let heights = (0..nx * ny)
            .map(|i| (i % nx) as f64 * gsd * beta.tan())
            .collect();
        let dem = HeightField {
            nx,
            ny,
            gsd_m: gsd,
            heights_m: heights,
        };
        let (sza, saa) = (50.0f64, 270.0f64);
        let t = terrain_illumination(&dem, sza, saa, None, 64, 3).unwrap();
        let n = DVec3::new(-beta.sin(), 0.0, beta.cos());
        let want = n.dot(direction_from_angles(sza, saa));
        let svf_want = (1.0 + beta.cos()) / 2.0;
        let (mut d, mut s, mut k) = (0.0, 0.0, 0.0);
        for r in 10..30 {
            for c in 10..30 {
                d += t.direct_factor[r * nx + c];
                s += t.sky_view[r * nx + c];
                k += 1.0;
            }
        }
        assert!((d / k - want).abs() < 1e-4, "cos i {} vs {want}", d / k);
        assert!(
            (s / k - svf_want).abs() < 0.01,
            "svf {} vs {svf_want}",
            s / k
        );
        // An isotropic dome gives the same sky share; a dome bright only towards the west (the way the
        // slope faces) gives more.
        let iso = SkyDome::isotropic(&[1.0]).unwrap();
        let zen: Vec<f64> = (0..9).map(|i| 5.0 + 10.0 * i as f64).collect();
        let rad: Vec<f64> = (0..9 * 8)
            .map(|c| if c % 8 == 6 { 50.0 } else { 1.0 })
            .collect();
        let west = SkyDome::new(&zen, 8, 1, rad).unwrap();
        let mean = |t: &TerrainIllumination| {
            let mut a = 0.0;
            for r in 10..30 {
                for c in 10..30 {
                    a += t.sky_factor[r * nx + c];
                }
            }
            a / 400.0
        };
        let ti = terrain_illumination(&dem, sza, saa, Some(&iso), 64, 3).unwrap();
        assert!(
            (mean(&ti) - svf_want).abs() < 0.01,
            "isotropic dome {}",
            mean(&ti)
        );
        let tw = terrain_illumination(&dem, sza, saa, Some(&west), 64, 3).unwrap();
        assert!(mean(&tw) > svf_want + 0.03, "western dome {}", mean(&tw));
    }
}
