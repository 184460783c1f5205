//! Terrain effects against analytic values (a V-shaped valley: sky-view factor, cast shadow and the
//! cosine law of direct irradiance) and the `volumetric` mode against the analytic single-scattering path
//! radiance of a homogeneous slab.
mod common;
use chimes_renderer::*;
use common::*;

const BETA_DEG: f64 = 30.0;

/// A valley along y: z = |x| tan β, 64 × 256 samples at 1 m.
fn valley() -> HeightField {
    let (nx, ny) = (64usize, 256usize);
    let t = BETA_DEG.to_radians().tan();
    let mut h = Vec::with_capacity(nx * ny);
    for _ in 0..ny {
        for c in 0..nx {
            let x = c as f64 + 0.5 - nx as f64 / 2.0;
            h.push(x.abs() * t);
        }
    }
    HeightField {
        nx,
        ny,
        gsd_m: 1.0,
        heights_m: h,
    }
}

/// Atmosphere with Lp = 0, τdir = 1, τdif = 0, s = 0: the sensor sees the surface-leaving radiance.
fn transparent(nb: usize, e_global: f64) -> PathAtmosphere {
    PathAtmosphere {
        path_radiance: vec![0.0; nb],
        t_up_direct: vec![1.0; nb],
        t_up_diffuse: vec![0.0; nb],
        e_global_black: vec![e_global; nb],
        spherical_albedo: vec![0.0; nb],
        delta_upwelled_radiance: vec![0.0; nb],
    }
}

/// Analytic sky-view factor of a point at x0 > 0 on the east wall of an infinitely long V valley whose
/// opposite rim is at (−xr, xr tan β): F = (1 − sin α_E)/2, α_E the rim's angle from the normal towards
/// the uphill tangent (2-D view factor of an infinitely long strip).
fn svf_analytic(x0: f64, xr: f64) -> f64 {
    let b = BETA_DEG.to_radians();
    let (px, pz) = (x0, x0 * b.tan());
    let (ex, ez) = (-xr, xr * b.tan());
    let (dx, dz) = (ex - px, ez - pz);
    let len = (dx * dx + dz * dz).sqrt();
    let sin_a = (dx * b.cos() + dz * b.sin()) / len;
    0.5 * (1.0 - sin_a)
}

#[test]
fn v_valley_sky_view_factor_and_shadowing_match_analytic_values() {
    let nb = 2;
    let dem = valley();
    let n = dem.nx * dem.ny;
    let rho = 0.5;
    let e_n = 1000.0;
    let sun_zenith: f64 = 70.0;
    let mut input = scene_input(
        nb,
        dem,
        vec![material("rock", nb, rho, Brdf::Lambertian)],
        vec![0; n],
        transparent(nb, 0.0),
    );
    // Sun in the west; no sky light, so the sensor sees only direct sunlight (shadowed or not).
    input.sun_zenith_deg = sun_zenith;
    input.sun_azimuth_deg = 270.0;
    input.sun_irradiance_normal = vec![e_n; nb];
    input.atmosphere.e_global_black = vec![e_n * sun_zenith.to_radians().cos(); nb];
    input.sky = None;
    input.sensor_altitude_m = 400.0;
    let scene = Scene::build(input).unwrap();
    // 256 spp: the west-wall bound below allows ~4 of the rare escaping rays per column (each adds
    // ≈ 0.013); at 64 spp a column's count is Poisson with mean ≈ 1 and exceeds it for some seeds.
    let mut s = RenderSettings::new(64, 64, 1.0, 256);
    s.projection = Projection::Orthographic;
    s.max_bounces = 0;
    s.aux = true;
    let (img, aux, _) = render_all(&scene, &s);
    let na = AUX_LAYERS.len();
    let column = |c: usize| (0..64).map(move |r| r * 64 + c);
    // Sky-view factor on the east wall at x = c + 0.5 − 32 (rim of the west wall at x = −31.5).
    for c in [36usize, 42, 50, 58] {
        let x0 = c as f64 + 0.5 - 32.0;
        let want = svf_analytic(x0, 31.5);
        let got: f64 = column(c).map(|p| aux[p * na] as f64).sum::<f64>() / 64.0;
        let se = (want * (1.0 - want) / (64.0 * 64.0)).sqrt();
        assert!(
            (got - want).abs() < 4.0 * se + 0.01,
            "x0={x0}: sky-view factor {got} vs {want}"
        );
    }
    // Flat valley floor far from rims is not a test point; a horizontal plane has F = 1:
    assert!(svf_analytic(1e-9, 1e9) > 0.74 && svf_analytic(1e-9, 1e9) < 0.76);
    // Shadow boundary on the east wall: x_s = xr (tanβ − tanε)/(tanβ + tanε), ε the solar elevation.
    let (tb, te) = (
        BETA_DEG.to_radians().tan(),
        (90.0 - sun_zenith).to_radians().tan(),
    );
    let xs = 31.5 * (tb - te) / (tb + te);
    let lit = e_n * rho / PI * (sun_zenith - BETA_DEG).to_radians().cos();
    for c in 33..63usize {
        let x0 = c as f64 + 0.5 - 32.0;
        if (x0 - xs).abs() < 1.0 {
            continue;
        }
        let (mean, _, _) = stats_of(&img, nb, 0, column(c));
        let sun_vis: f64 = column(c).map(|p| aux[p * na + 1] as f64).sum::<f64>() / 64.0;
        if x0 > xs {
            assert!(
                (mean - lit).abs() < 2e-3 * lit,
                "x0={x0}: lit wall {mean} vs E cos i ρ/π = {lit}"
            );
            assert!(sun_vis > 0.999, "x0={x0}: sun visibility {sun_vis}");
        } else {
            // Only the rare BRDF rays leaving through the valley's open ends see the outside ground.
            assert!(
                mean.abs() < 5e-4 * lit,
                "x0={x0}: shadowed wall radiance {mean}"
            );
            assert!(sun_vis < 1e-9);
        }
    }
    // The west wall faces away from the low western sun... it faces east, so β + θs > 90° self-shadows it.
    let lit = 1000.0 * 0.5 / PI * (sun_zenith - BETA_DEG).to_radians().cos();
    for c in 8..30usize {
        let (mean, _, _) = stats_of(&img, nb, 1, column(c));
        assert!(
            mean.abs() < 5e-4 * lit,
            "column {c}: west wall should be dark, got {mean}"
        );
    }
}

#[test]
fn terrain_reflected_light_brightens_shadowed_wall() {
    // Same valley, one bounce allowed: the shadowed part now receives light reflected by the lit wall.
    let nb = 1;
    let dem = valley();
    let n = dem.nx * dem.ny;
    let mut input = scene_input(
        nb,
        dem,
        vec![material("rock", nb, 0.5, Brdf::Lambertian)],
        vec![0; n],
        transparent(nb, 0.0),
    );
    input.sun_zenith_deg = 70.0;
    input.sun_azimuth_deg = 270.0;
    input.sun_irradiance_normal = vec![1000.0];
    input.atmosphere.e_global_black = vec![1000.0 * 70f64.to_radians().cos()];
    input.sky = None;
    input.sensor_altitude_m = 400.0;
    let scene = Scene::build(input).unwrap();
    let mut s = RenderSettings::new(64, 16, 1.0, 32);
    s.projection = Projection::Orthographic;
    s.max_bounces = 1;
    let (img, _, _) = render_all(&scene, &s);
    let col = |c: usize| (0..16).map(move |r| r * 64 + c);
    let (west, _, _) = stats_of(&img, nb, 0, col(20));
    assert!(west > 1.0, "terrain-reflected light missing: {west}");
}

#[test]
fn volumetric_single_scattering_matches_analytic_slab() {
    let nb = 3;
    let tau = [0.02, 0.05, 0.1];
    let (h, ssa, g, mu_s) = (1000.0, 0.9, 0.6, 30f64.to_radians().cos());
    let dem = HeightField::flat(16, 16, 1.0, 0.0);
    let mut input = scene_input(
        nb,
        dem,
        vec![material("black", nb, 0.0, Brdf::Lambertian)],
        vec![0; 256],
        transparent(nb, 0.0),
    );
    input.sun_zenith_deg = 30.0;
    input.sun_azimuth_deg = 0.0;
    input.sun_irradiance_normal = vec![0.0; nb];
    input.sky = None;
    input.sensor_altitude_m = h;
    let e_top = [1500.0, 1200.0, 900.0];
    input.slab = Some(SlabInput {
        extinction_per_m: tau.iter().map(|t| t / h).collect(),
        single_scattering_albedo: vec![ssa; nb],
        asymmetry: vec![g; nb],
        sun_irradiance_top: e_top.to_vec(),
        sky_top: None,
    });
    let scene = Scene::build(input).unwrap();
    let mut s = RenderSettings::new(64, 64, 1.0, 64);
    s.projection = Projection::Orthographic;
    s.adjacency = Adjacency::Volumetric(VolumetricSettings {
        max_scatter_orders: 1,
    });
    let (img, _, _) = render_all(&scene, &s);
    // L = ω0 p(Θ) E_top (1 − e^{−τ(1 + 1/μs)}) / (1 + 1/μs), cosΘ = −μs (sunlight scattered to the zenith).
    let p = (1.0 - g * g) / (4.0 * PI * (1.0 + g * g + 2.0 * g * mu_s).powf(1.5));
    for b in 0..nb {
        let k = 1.0 + 1.0 / mu_s;
        let want = ssa * p * e_top[b] * (1.0 - (-tau[b] * k).exp()) / k;
        let (mean, sd, n) = stats_of(&img, nb, b, 0..64 * 64);
        let se = sd / (n as f64).sqrt();
        assert!(
            (mean - want).abs() < 4.0 * se,
            "band {b} τ={}: volumetric {mean} ± {se} vs analytic {want}",
            tau[b]
        );
        assert!(se < 0.03 * want, "test too noisy: {se} vs {want}");
    }
}
