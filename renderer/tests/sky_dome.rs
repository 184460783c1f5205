//! The anisotropic sky dome as an environment map (paper section 5.1): a flat Lambertian scene under a
//! strongly anisotropic dome must still give eq. 11 (the dome's cosine-weighted integral is the diffuse
//! irradiance), and the importance-sampled dome with MIS must agree with plain BRDF sampling — on a
//! Lambertian and on a glossy ground — within the Monte Carlo error. The degree of polarisation the dome
//! carries comes out as the `sky_dop` auxiliary layer, diluted by the unpolarised ground back-scatter.
mod common;
use chimes_renderer::*;
use common::*;

/// A dome with a bright circumsolar region and a bright horizon: far from isotropic.
fn anisotropic_dome(nb: usize, sun_az_deg: f64) -> SkyDome {
    let zen: Vec<f64> = (0..9).map(|i| 5.0 + 10.0 * i as f64).collect();
    let naz = 24;
    let sun = sky::direction_from_angles(37.5, sun_az_deg);
    let mut rad = Vec::new();
    for z in &zen {
        for ia in 0..naz {
            let d = sky::direction_from_angles(*z, ia as f64 * 360.0 / naz as f64);
            let c = d.dot(sun);
            for b in 0..nb {
                let circumsolar = 40.0 * (4.0 * (c - 1.0)).exp() * (1.0 + 0.3 * b as f64);
                rad.push(2.0 + circumsolar + 3.0 * (z / 90.0).powi(4));
            }
        }
    }
    SkyDome::new(&zen, naz, nb, rad).unwrap()
}

fn eq11(atm: &PathAtmosphere, b: usize, rho: f64) -> f64 {
    atm.path_radiance[b]
        + (atm.t_up_direct[b] + atm.t_up_diffuse[b]) * atm.e_global_black[b] * rho
            / PI
            / (1.0 - atm.spherical_albedo[b] * rho)
}

fn flat_scene(nb: usize, rho: f64, brdf: Brdf, dop: Option<f64>) -> (Scene, PathAtmosphere) {
    let atm = atmosphere(nb);
    let dem = HeightField::flat(20, 20, 1.0, 50.0);
    let mut input = scene_input(
        nb,
        dem,
        vec![material("ground", nb, rho, brdf)],
        vec![0; 400],
        atm.clone(),
    );
    // Half the global irradiance diffuse: the dome matters.
    input.sun_irradiance_normal = sun_normal(&atm, 37.5, 0.5);
    let dome = anisotropic_dome(nb, input.sun_azimuth_deg);
    let dome = match dop {
        Some(p) => {
            let n = dome.radiance(0).len() * 9 * 24;
            dome.with_dop(vec![p; n]).unwrap()
        }
        None => dome,
    };
    input.sky = Some(dome);
    (Scene::build(input).unwrap(), atm)
}

/// Per-band image mean and its standard error.
fn band_means(img: &[f32], nb: usize, n: usize) -> Vec<(f64, f64)> {
    (0..nb)
        .map(|b| {
            let (m, sd, k) = stats_of(img, nb, b, 0..n);
            (m, sd / (k as f64).sqrt())
        })
        .collect()
}

#[test]
fn flat_lambertian_under_anisotropic_dome_gives_eq11_with_both_samplers() {
    let (nb, rho) = (4, 0.35);
    let (scene, atm) = flat_scene(nb, rho, Brdf::Lambertian, None);
    let n = 16 * 16;
    let mut means = Vec::new();
    for sampling in [SkySampling::Importance, SkySampling::Brdf] {
        let mut s = RenderSettings::new(16, 16, 1.0, 8);
        s.projection = Projection::Orthographic;
        s.sky_sampling = sampling;
        s.seed = 3;
        let (img, _, _) = render_all(&scene, &s);
        let m = band_means(&img, nb, n);
        for (b, &(mean, se)) in m.iter().enumerate() {
            let want = eq11(&atm, b, rho);
            assert!(
                (mean - want).abs() < 4.0 * se + 1e-4 * want,
                "{sampling:?} band {b}: {mean} ± {se} vs eq. 11 {want}"
            );
        }
        means.push(m);
    }
    // Importance sampling of the dome must not be noisier than BRDF sampling on this dome.
    for b in 0..nb {
        assert!(
            means[0][b].1 <= 1.05 * means[1][b].1,
            "band {b}: importance-sampled σ {} vs BRDF-sampled σ {}",
            means[0][b].1,
            means[1][b].1
        );
    }
}

#[test]
fn glossy_ground_importance_and_brdf_sampling_agree() {
    let nb = 3;
    let brdf = Brdf::Phong {
        specular_fraction: 0.4,
        exponent: 30.0,
    };
    let (scene, _) = flat_scene(nb, 0.3, brdf, None);
    let n = 16 * 16;
    let mut res = Vec::new();
    for sampling in [SkySampling::Importance, SkySampling::Brdf] {
        let mut s = RenderSettings::new(16, 16, 1.0, 16);
        s.projection = Projection::Orthographic;
        s.sky_sampling = sampling;
        s.seed = 5;
        s.max_bounces = 0;
        let (img, _, _) = render_all(&scene, &s);
        res.push(band_means(&img, nb, n));
    }
    for b in 0..nb {
        let ((m1, e1), (m2, e2)) = (res[0][b], res[1][b]);
        let tol = 4.0 * (e1 * e1 + e2 * e2).sqrt();
        assert!(
            (m1 - m2).abs() < tol,
            "band {b}: importance {m1} ± {e1} vs BRDF {m2} ± {e2}"
        );
    }
}

#[test]
fn sky_dop_layer_is_the_irradiance_weighted_dome_dop() {
    let (nb, rho) = (3, 0.4);
    let p = 0.3;
    let (scene, atm) = flat_scene(nb, rho, Brdf::Lambertian, Some(p));
    let mut s = RenderSettings::new(8, 8, 1.0, 16);
    s.projection = Projection::Orthographic;
    s.aux = true;
    let (_, aux, _) = render_all(&scene, &s);
    let na = AUX_LAYERS.len();
    let k = AUX_LAYERS.iter().position(|n| *n == "sky_dop").unwrap();
    let got: f64 = (0..64).map(|px| aux[px * na + k] as f64).sum::<f64>() / 64.0;
    // Dome irradiance (diffuse part of Eg(0)) is polarised at p; the back-scattered sky s ρ̄ Eg/(1 − s ρ̄)
    // is not.
    let mu_s = 37.5f64.to_radians().cos();
    let (mut own, mut total) = (0.0, 0.0);
    for b in 0..nb {
        let e_dif = atm.e_global_black[b] - scene.sun.irradiance_normal[b] * mu_s;
        own += e_dif;
        total += e_dif + PI * atm.backscattered_sky_radiance(b, rho);
    }
    let want = p * own / total;
    assert!(
        (got - want).abs() < 0.01,
        "sky_dop {got} vs irradiance-weighted {want}"
    );
    assert!(want < p - 0.02, "test must see the dilution");
}
