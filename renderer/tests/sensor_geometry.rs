//! Sensor geometry (paper section 4.2): frame, pushbroom and orthographic views. On flat homogeneous
//! terrain all three give the same image (eq. 11) — with stratified or Poisson-disc pixel samples; over a
//! raised roof the along-track relief displacement is analytic: none for the pushbroom (each row has its
//! own perspective centre above it), a central projection for the frame camera, and the across-track
//! displacement of the pushbroom equals the frame camera's.
mod common;
use chimes_renderer::*;
use common::*;
use glam::Vec3A;

fn eq11(atm: &PathAtmosphere, b: usize, rho: f64) -> f64 {
    atm.path_radiance[b]
        + (atm.t_up_direct[b] + atm.t_up_diffuse[b]) * atm.e_global_black[b] * rho
            / PI
            / (1.0 - atm.spherical_albedo[b] * rho)
}

#[test]
fn flat_terrain_frame_pushbroom_orthographic_and_poisson_disc_all_give_eq11() {
    let (nb, rho) = (3, 0.25);
    let atm = atmosphere(nb);
    let dem = HeightField::flat(40, 40, 1.0, 10.0);
    let input = scene_input(
        nb,
        dem,
        vec![material("soil", nb, rho, Brdf::Lambertian)],
        vec![0; 1600],
        atm.clone(),
    );
    let scene = Scene::build(input).unwrap();
    for (projection, sampler) in [
        (Projection::Frame, PixelSampler::Stratified),
        (Projection::Pushbroom, PixelSampler::Stratified),
        (Projection::Pushbroom, PixelSampler::PoissonDisc),
        (Projection::Orthographic, PixelSampler::PoissonDisc),
    ] {
        let mut s = RenderSettings::new(24, 24, 1.0, 4);
        s.projection = projection;
        s.sampler = sampler;
        let (img, _, _) = render_all(&scene, &s);
        for b in 0..nb {
            let (mean, sd, n) = stats_of(&img, nb, b, 0..24 * 24);
            let want = eq11(&atm, b, rho);
            assert!(
                (mean - want).abs() < 4.0 * sd / (n as f64).sqrt() + 1e-4 * want,
                "{projection:?}/{sampler:?} band {b}: {mean} vs eq. 11 {want}"
            );
        }
    }
}

/// Covered length, in pixels, of a roof at `z_roof` seen through each pixel of a line of the image, from
/// the height layer (a pixel's mean hit height is z_roof × its covered fraction over a ground at 0).
fn covered(aux: &[f32], w: usize, pixels: impl Iterator<Item = usize>, z_roof: f64) -> f64 {
    let na = AUX_LAYERS.len();
    let k = AUX_LAYERS.iter().position(|n| *n == "height_m").unwrap();
    let _ = w;
    pixels.map(|p| aux[p * na + k] as f64 / z_roof).sum()
}

#[test]
fn roof_relief_displacement_is_analytic_for_frame_and_pushbroom() {
    let nb = 1;
    let atm = atmosphere(nb);
    let dem = HeightField::flat(100, 100, 1.0, 0.0);
    let (h_s, z_r) = (100.0, 40.0);
    // A floating horizontal roof: x ∈ [−15, 15], y ∈ [5, 25] m, 40 m up.
    let (x0, x1, y0, y1) = (-15.0f32, 15.0f32, 5.0f32, 25.0f32);
    let roof = Mesh {
        positions: vec![
            Vec3A::new(x0, y0, z_r as f32),
            Vec3A::new(x1, y0, z_r as f32),
            Vec3A::new(x1, y1, z_r as f32),
            Vec3A::new(x0, y1, z_r as f32),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        kinds: vec![SurfaceKind::Material(0); 2],
    };
    let mut input = scene_input(
        nb,
        dem,
        vec![material("m", nb, 0.2, Brdf::Lambertian)],
        vec![0; 100 * 100],
        atm,
    );
    input.extra_meshes = vec![roof];
    input.sensor_altitude_m = h_s;
    let scene = Scene::build(input).unwrap();
    let (w, h) = (64usize, 64usize);
    let col_c = w / 2; // pixel centre gx = 0.5
    let row_in = 17; // pixel centre gy = 32 − 17.5 = 14.5: on the roof in every view
    let mut got = std::collections::HashMap::new();
    for projection in [
        Projection::Orthographic,
        Projection::Pushbroom,
        Projection::Frame,
    ] {
        let mut s = RenderSettings::new(w, h, 1.0, 16);
        s.projection = projection;
        s.aux = true;
        s.max_bounces = 0;
        let (_, aux, _) = render_all(&scene, &s);
        let along = covered(&aux, w, (0..h).map(|r| r * w + col_c), z_r);
        let across = covered(&aux, w, (0..w).map(|c| row_in * w + c), z_r);
        got.insert(format!("{projection:?}"), (along, across));
    }
    // A ray from the perspective centre through focus-plane point g crosses the roof plane at
    // g (H − z)/H (focus plane z = 0, centre above 0): the roof [a, b] is seen over [a, b]·H/(H − z),
    // clipped to the image half-width 32.
    let k = h_s / (h_s - z_r);
    let clip = |a: f64, b: f64| b.min(32.0) - a.max(-32.0);
    let want = [
        ("Orthographic", (20.0, 30.0)),
        ("Pushbroom", (20.0, clip(-15.0 * k, 15.0 * k))),
        (
            "Frame",
            (clip(5.0 * k, 25.0 * k), clip(-15.0 * k, 15.0 * k)),
        ),
    ];
    for (name, (along, across)) in want {
        let (ga, gc) = got[name];
        println!("{name}: along {ga:.3} (want {along:.3}), across {gc:.3} (want {across:.3})");
        assert!(
            (ga - along).abs() < 0.35 && (gc - across).abs() < 0.35,
            "{name}: roof covers {ga} px along-track (want {along}), {gc} across (want {across})"
        );
    }
}
