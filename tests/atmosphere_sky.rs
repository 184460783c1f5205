//! Sky dome (paper section 5.1): the hemispheric integral of the downwelling sky radiance equals the diffuse
//! irradiance of the flux solution, and the Rayleigh degree of polarisation peaks 90° from the sun.
use chimes::atmosphere::config::AerosolModel;
use chimes::atmosphere::sky::rayleigh_dop;
use chimes::atmosphere::{AtmosphereConfig, AtmosphereModel};

fn cfg() -> AtmosphereConfig {
    let mut c = AtmosphereConfig::selene();
    c.cloud = None;
    c.aerosol.model = AerosolModel::Continental;
    c.aerosol.aot550 = 0.2;
    c.spectral.wavelengths_nm = Some(vec![450.0, 650.0, 870.0, 1600.0]);
    c.solver.scattering_step_nm = 0.0;
    c
}

#[test]
fn sky_integral_equals_diffuse_irradiance() {
    let c = cfg();
    let m = AtmosphereModel::new(&c).unwrap();
    let spec = m.compute(&c).unwrap();
    // midpoint rule in cos θ (40 bands) and azimuth (72 bins)
    let nz = 40;
    let mus: Vec<f64> = (0..nz).map(|i| (i as f64 + 0.5) / nz as f64).collect();
    let zen: Vec<f64> = mus
        .iter()
        .rev()
        .map(|m: &f64| m.acos().to_degrees())
        .collect();
    let az: Vec<f64> = (0..72).map(|i| 2.5 + 5.0 * i as f64).collect();
    let sky = m.sky_dome(&c, &zen, &az).unwrap();
    for w in 0..spec.len() {
        let mut e = 0.0;
        for (iz, z) in zen.iter().enumerate() {
            let mu = z.to_radians().cos();
            for ia in 0..az.len() {
                e += sky.radiance_w_m2_sr_um[sky.index(w, iz, ia)]
                    * mu
                    * (1.0 / nz as f64)
                    * (5f64.to_radians());
            }
        }
        let ed = spec.e_dif_ground_w_m2_um[w];
        println!(
            "{} nm: ∫L cosθ dΩ = {e:.3}, E_dif = {ed:.3}",
            spec.wavelength_nm[w]
        );
        assert!(
            (e / ed - 1.0).abs() < 0.03,
            "{} nm: {e} vs {ed}",
            spec.wavelength_nm[w]
        );
    }
    // brightest near the sun (circumsolar aerosol forward scattering)
    let w = 0;
    let (mut best, mut bi) = (0.0, (0, 0));
    for iz in 0..zen.len() {
        for ia in 0..az.len() {
            let v = sky.radiance_w_m2_sr_um[sky.index(w, iz, ia)];
            if v > best {
                best = v;
                bi = (iz, ia);
            }
        }
    }
    assert!(
        (zen[bi.0] - 37.5).abs() < 12.0 && (az[bi.1] - 199.88).abs() < 20.0,
        "brightest at {:?}",
        (zen[bi.0], az[bi.1])
    );
}

#[test]
fn dop_peaks_ninety_degrees_from_sun() {
    assert!(rayleigh_dop(0.0, 0.0).abs() < 1e-12);
    assert!((rayleigh_dop(std::f64::consts::FRAC_PI_2, 0.0) - 1.0).abs() < 1e-12);
    // depolarisation 0.0283 limits the maximum to (1-ρ)/(1+ρ) = 0.945
    assert!((rayleigh_dop(std::f64::consts::FRAC_PI_2, 0.0283) - 0.9450).abs() < 1e-3);
    let c = cfg();
    let m = AtmosphereModel::new(&c).unwrap();
    // sun at 37.5°, az 199.88: the point 90° away along the solar vertical is at zenith 52.5° opposite azimuth
    let sky = m.sky_dome(&c, &[52.5, 37.5], &[19.88]).unwrap();
    let (d90, d_near) = (sky.dop[sky.index(0, 0, 0)], sky.dop[sky.index(0, 1, 0)]);
    // aerosol (AOT 0.2) scattering is counted as unpolarised, so the maximum is below the Rayleigh 0.945
    assert!(d90 > 0.3 && d90 < 0.945 && d90 > d_near, "{d90} {d_near}");
}

/// Cosine integral ∫ L cos θ dΩ of wavelength `w` of a dome on the midpoint grid of `midpoint_grid`.
fn cosine_integral(sky: &chimes::atmosphere::sky::SkyDome, w: usize) -> f64 {
    let (nz, na) = (sky.zenith_deg.len(), sky.azimuth_deg.len());
    let mut e = 0.0;
    for (iz, z) in sky.zenith_deg.iter().enumerate() {
        for ia in 0..na {
            e += sky.radiance_w_m2_sr_um[sky.index(w, iz, ia)] * z.to_radians().cos() / nz as f64
                * (2.0 * std::f64::consts::PI / na as f64);
        }
    }
    e
}

/// Midpoint rule in cos θ (40 bands) and azimuth (72 bins).
fn midpoint_grid() -> (Vec<f64>, Vec<f64>) {
    let nz = 40;
    let zen = (0..nz)
        .rev()
        .map(|i| ((i as f64 + 0.5) / nz as f64).acos().to_degrees())
        .collect();
    (zen, (0..72).map(|i| 2.5 + 5.0 * i as f64).collect())
}

#[test]
fn sensor_level_sky_limits_and_ground_coupling() {
    let (zen, az) = midpoint_grid();
    // A sensor 2 m above the ground sees the ground-level sky, and the white-ground increment of its dome
    // carries the coupling of the 1-D model: ∫ΔL cos θ dΩ = E_g,black · s/(1 − s).
    let mut c = cfg();
    c.geometry.sensor_altitude_km = 0.002;
    let m = AtmosphereModel::new(&c).unwrap();
    let spec = m.compute(&c).unwrap();
    let ground = m.sky_dome(&c, &zen, &az).unwrap();
    let at = m.sky_dome_at_sensor(&c, &zen, &az).unwrap();
    for w in 0..spec.len() {
        let (eb, eg) = (cosine_integral(&at.black, w), cosine_integral(&ground, w));
        let s = spec.spherical_albedo[w];
        let e_black = spec.e_dir_ground_w_m2_um[w] + spec.e_dif_ground_w_m2_um[w];
        let (ec, want) = (
            cosine_integral(&at.white_minus_black, w),
            e_black * s / (1.0 - s),
        );
        println!(
            "{} nm: black dome {eb:.3} vs ground dome {eg:.3}; white − black {ec:.3} vs E s/(1 − s) {want:.3}",
            spec.wavelength_nm[w]
        );
        assert!((eb / eg - 1.0).abs() < 0.005, "{eb} vs {eg}");
        assert!((ec / want - 1.0).abs() < 0.03, "{ec} vs {want}");
    }
    // At the Selene sensor (0.944 km) less air is above: a dimmer sky, more so in the blue.
    let c = cfg();
    let m = AtmosphereModel::new(&c).unwrap();
    let ground = m.sky_dome(&c, &zen, &az).unwrap();
    let at = m.sky_dome_at_sensor(&c, &zen, &az).unwrap();
    let ratio: Vec<f64> = (0..2)
        .map(|w| cosine_integral(&at.black, w) / cosine_integral(&ground, w))
        .collect();
    assert!(
        ratio[0] < 1.0 && ratio[1] < 1.0 && ratio[0] > 0.3,
        "{ratio:?}"
    );
    // Above the atmosphere nothing comes down.
    let mut c = cfg();
    c.geometry.sensor_altitude_km = 120.0;
    let at = m.sky_dome_at_sensor(&c, &zen, &az).unwrap();
    assert!(at.black.radiance_w_m2_sr_um.iter().all(|&l| l.abs() < 1e-9));
}
