//! The ledger's deferred band work (`ledger`: per-pixel sums by material multiset and emitter, expanded once)
//! against the band-vector throughput carried vertex by vertex: the same random paths must give the same
//! surface-leaving radiance in every band, on terrain with two spectrally different Lambertian materials and
//! a glossy one (paths that switch from deferred to band-vector mode), under a non-uniform and a uniform dome.
mod common;
use chimes_renderer::integrator::{PathSettings, RayCounts, Scratch};
use chimes_renderer::ledger::Ledger;
use chimes_renderer::*;
use common::*;
use glam::DVec3;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn rolling_scene(nb: usize, uniform_sky: bool) -> Scene {
    let n = 60;
    let heights = (0..n * n)
        .map(|i| {
            let (x, y) = ((i % n) as f64, (i / n) as f64);
            20.0 + 12.0 * (x / 3.0).sin() * (y / 4.0).cos() + 2.0 * ((x + 2.0 * y) / 2.1).sin()
        })
        .collect();
    let dem = HeightField {
        nx: n,
        ny: n,
        gsd_m: 1.0,
        heights_m: heights,
    };
    let spectral = |a: f64, b: f64| -> Vec<f64> {
        (0..nb)
            .map(|i| a + b * (i as f64 / nb as f64 * 5.0).sin().abs())
            .collect()
    };
    let mut glossy = material(
        "glossy",
        nb,
        0.3,
        Brdf::Phong {
            specular_fraction: 0.2,
            exponent: 15.0,
        },
    );
    glossy.reflectance = spectral(0.2, 0.3);
    let mut grass = material("grass", nb, 0.0, Brdf::Lambertian);
    grass.reflectance = spectral(0.05, 0.6);
    let mut soil = material("soil", nb, 0.0, Brdf::Lambertian);
    soil.reflectance = spectral(0.4, -0.3);
    let mut state = 7u64;
    let ids = (0..n * n)
        .map(|i| {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            match (state >> 33) % 10 {
                0 => 2,
                k if k < 5 || i % 7 == 0 => 0,
                _ => 1,
            }
        })
        .collect();
    let mut input = scene_input(nb, dem, vec![grass, soil, glossy], ids, atmosphere(nb));
    if uniform_sky {
        input.sky = None;
    }
    Scene::build(input).unwrap()
}

#[test]
fn deferred_band_products_equal_the_band_vector_throughput() {
    let nb = 37;
    for (uniform_sky, sky_sampling) in [
        (false, SkySampling::Importance),
        (false, SkySampling::Brdf),
        (true, SkySampling::Brdf),
    ] {
        let scene = rolling_scene(nb, uniform_sky);
        assert_eq!(scene.sky.is_uniform(), uniform_sky);
        let path = PathSettings {
            max_bounces: 3,
            rr_depth: 2,
            sky_view_ray: false,
            sky_sampling,
        };
        let mut ledger = Ledger::new(&scene);
        let (mut sa, mut sb) = (Scratch::new(nb), Scratch::new(nb));
        let mut rays = Xoshiro256PlusPlus::seed_from_u64(3);
        let (mut bounces, mut checked) = (0, 0);
        for k in 0..400u64 {
            let o = DVec3::new(
                rays.random_range(-20.0..20.0),
                rays.random_range(-20.0..20.0),
                200.0,
            );
            let d = DVec3::new(
                rays.random_range(-0.05..0.05),
                rays.random_range(-0.05..0.05),
                -1.0,
            )
            .normalize();
            let Some(hit) = scene.accel.closest(o, d, f64::INFINITY) else {
                continue;
            };
            let (mut a, mut b) = (vec![0.0; nb], vec![0.0; nb]);
            let (mut ca, mut cb) = (RayCounts::default(), RayCounts::default());
            let mut ra = Xoshiro256PlusPlus::seed_from_u64(k);
            let mut rb = Xoshiro256PlusPlus::seed_from_u64(k);
            let settings = &path;
            scene.shade_surface(
                hit,
                d,
                false,
                settings,
                &mut ra,
                &mut sa,
                &mut a,
                &mut ca,
                None,
                None,
                Some(&mut ledger),
            );
            ledger.flush(&scene, &mut a);
            scene.shade_surface(
                hit, d, false, settings, &mut rb, &mut sb, &mut b, &mut cb, None, None, None,
            );
            assert_eq!(ca, cb, "ray {k}: the same path");
            bounces += ca.bounce;
            for (band, (x, y)) in a.iter().zip(&b).enumerate() {
                assert!(
                    (x - y).abs() <= 1e-12 * y.abs().max(1e-3),
                    "ray {k} band {band}: deferred {x} vs band vector {y}"
                );
            }
            checked += 1;
        }
        // Cosine-sampled continuations reach further vertices (multi-vertex deferred and switching paths).
        assert!(checked > 350, "{checked} paths");
        if sky_sampling == SkySampling::Brdf {
            assert!(
                2 * bounces > 3 * checked as u64,
                "{checked} paths, {bounces} bounces"
            );
        }
    }
}
