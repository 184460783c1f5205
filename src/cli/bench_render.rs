//! `chimes bench render`: speed of the path tracer on a synthetic rolling DEM (~500k triangles), 448 bands,
//! 512 × 512 pixels at 16 spp, with one thread and with all threads (the baseline is the one-thread run of
//! the same invocation). Prints Mrays/s, samples/s, speed-up and peak RSS.
//!
//! Then the peer in the same run: the same terrain mesh, written to `.npy` files, rendered by Mitsuba 3
//! (`scalar_spectral`, via `notebooks/mitsuba_render_driver.py`, when `mitsuba` imports in `--python`) and
//! by chimes under a comparable light set (one diffuse material, directional-type sun, constant sky),
//! printed as chimes/Mitsuba ratios of camera samples per CPU-second and per wall-second.
use anyhow::Context;
use chimes_renderer::*;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `chimes bench render`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Image edge, pixels.
    #[arg(long, default_value_t = 512)]
    pub size: usize,
    /// DEM edge, samples (2·(n+1)² triangles).
    #[arg(long, default_value_t = 500)]
    pub dem: usize,
    /// Samples per pixel.
    #[arg(long, default_value_t = 16)]
    pub spp: u32,
    /// Bands carried along each path.
    #[arg(long, default_value_t = 448)]
    pub bands: usize,
    /// Adjacency model: none, boaem, tiaem.
    #[arg(long, default_value = "none")]
    pub adjacency: String,
    /// Skip the single-thread baseline.
    #[arg(long)]
    pub skip_single: bool,
    /// Skip the Mitsuba comparison.
    #[arg(long)]
    pub skip_peer: bool,
    /// Python interpreter that can `import mitsuba` (3.x) for the comparison.
    #[arg(long, default_value = "python3")]
    pub python: String,
    /// Renders per renderer and thread count in the peer table (chimes and Mitsuba alternately); the
    /// fastest of each by CPU time is kept, so a load spike on the shared machine hits neither alone.
    #[arg(long, default_value_t = 1)]
    pub repeats: usize,
    /// The Mitsuba driver script.
    #[arg(long, default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/notebooks/mitsuba_render_driver.py"))]
    pub peer_driver: PathBuf,
}

/// A synthetic scene: rolling hills with ridges, four materials (two glossy), a non-uniform sky.
pub fn synthetic_scene(dem_n: usize, nb: usize, seed: u64) -> anyhow::Result<Scene> {
    Ok(Scene::build(synthetic_input(dem_n, nb, seed)?)?)
}

/// The synthetic scene's inputs (see [`synthetic_scene`]).
pub fn synthetic_input(dem_n: usize, nb: usize, seed: u64) -> anyhow::Result<SceneInput> {
    let gsd = 0.7;
    let mut h = Vec::with_capacity(dem_n * dem_n);
    for r in 0..dem_n {
        for c in 0..dem_n {
            let (x, y) = (c as f64 * gsd, r as f64 * gsd);
            h.push(
                20.0 + 8.0 * (x / 37.0).sin() * (y / 29.0).cos()
                    + 3.0 * ((x + 2.0 * y) / 11.0).sin()
                    + 0.5 * ((x * 0.9 - y) / 2.3).cos(),
            );
        }
    }
    let dem = HeightField {
        nx: dem_n,
        ny: dem_n,
        gsd_m: gsd,
        heights_m: h,
    };
    let f = |a: f64, b: f64| {
        (0..nb)
            .map(|i| a + b * i as f64 / nb as f64)
            .collect::<Vec<f64>>()
    };
    let e_g = f(1500.0, -1300.0);
    let s = f(0.2, -0.17);
    let t_dif = f(0.09, -0.07);
    let atm = PathAtmosphere {
        path_radiance: f(15.0, -14.0),
        t_up_direct: f(0.88, 0.1),
        t_up_diffuse: t_dif.clone(),
        delta_upwelled_radiance: (0..nb)
            .map(|b| t_dif[b] * e_g[b] / (std::f64::consts::PI * (1.0 - s[b])))
            .collect(),
        e_global_black: e_g.clone(),
        spherical_albedo: s,
    };
    let mu_s = 37.5f64.to_radians().cos();
    let sun: Vec<f64> = e_g.iter().map(|e| 0.8 * e / mu_s).collect();
    let spectral = |k: usize| -> Vec<f64> {
        (0..nb)
            .map(|b| {
                (0.05
                    + 0.1 * k as f64
                    + 0.3 * ((b as f64 / nb as f64) * (3.0 + k as f64)).sin().abs())
                .min(0.95)
            })
            .collect()
    };
    let materials = vec![
        Material {
            name: "grass".into(),
            reflectance: spectral(0),
            brdf: Brdf::Lambertian,
        },
        Material {
            name: "soil".into(),
            reflectance: spectral(1),
            brdf: Brdf::Lambertian,
        },
        Material {
            name: "concrete".into(),
            reflectance: spectral(2),
            brdf: Brdf::Phong {
                specular_fraction: 0.1,
                exponent: 20.0,
            },
        },
        Material {
            name: "panel".into(),
            reflectance: spectral(3),
            brdf: Brdf::TorranceSparrow {
                specular_fraction: 0.2,
                roughness: 0.3,
                fresnel_f0: 0.04,
            },
        },
    ];
    let mut state = seed | 1;
    let ids = (0..dem_n * dem_n)
        .map(|i| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let blob = ((i % dem_n) / 40 + (i / dem_n) / 40) % 4;
            if state % 10 == 0 {
                (state % 4) as u32
            } else {
                blob as u32
            }
        })
        .collect();
    let zen: Vec<f64> = (0..9).map(|i| 5.0 + 10.0 * i as f64).collect();
    let naz = 24;
    let mut rad = Vec::with_capacity(zen.len() * naz * nb);
    for z in &zen {
        for a in 0..naz {
            for b in 0..nb {
                rad.push(
                    (1.0 + z / 60.0)
                        * (1.2 + (a as f64 * 0.26).cos())
                        * (1.0 + b as f64 / nb as f64),
                );
            }
        }
    }
    let input = SceneInput {
        bands: nb,
        flat_terrain: false,
        extra_meshes: vec![],
        surfaces: Surfaces {
            bands: nb,
            materials,
            texture: Texture {
                nx: dem_n,
                ny: dem_n,
                gsd_m: gsd,
                data: TexelData::MaterialMap(ids),
            },
        },
        sun_zenith_deg: 37.5,
        sun_azimuth_deg: 199.88,
        sun_irradiance_normal: sun,
        sky: Some(SkyDome::new(&zen, naz, nb, rad)?),
        normalise_sky: true,
        atmosphere: atm,
        sensor_altitude_m: 944.0,
        slab: None,
        dem,
    };
    Ok(input)
}

/// Reflectance of the comparison scene's one diffuse material, and its constant sky radiance.
const PEER_REFLECTANCE: f64 = 0.3;
const PEER_SKY_RADIANCE: f64 = 30.0;

/// The comparison scene: the synthetic terrain with one Lambertian material and a constant sky, as the
/// Mitsuba driver renders it.
pub fn peer_scene(dem_n: usize, nb: usize) -> anyhow::Result<Scene> {
    let mut input = synthetic_input(dem_n, nb, 1)?;
    input.surfaces.materials = vec![Material {
        name: "diffuse".into(),
        reflectance: vec![PEER_REFLECTANCE; nb],
        brdf: Brdf::Lambertian,
    }];
    input.surfaces.texture.data = TexelData::MaterialMap(vec![
        0;
        input.surfaces.texture.nx
            * input.surfaces.texture.ny
    ]);
    input.sky = Some(SkyDome::isotropic(&vec![PEER_SKY_RADIANCE; nb])?);
    input.normalise_sky = false;
    Ok(Scene::build(input)?)
}

/// Peak resident set size of this process, MB (Linux `VmHWM`; 0 where unavailable).
pub fn peak_rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
        })
        .map_or(0.0, |kb| kb / 1024.0)
}

/// CPU time (user + system) consumed by this process so far, s (Linux `/proc/self/stat`; 0 elsewhere).
pub fn process_cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return 0.0;
    };
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15 (1-based).
    let Some(rest) = stat.rfind(')').map(|i| &stat[i + 1..]) else {
        return 0.0;
    };
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(0.0);
    (ticks(11) + ticks(12)) / 100.0
}

/// Parse an adjacency model name into its default settings.
pub fn parse_adjacency(name: &str) -> anyhow::Result<Adjacency> {
    Ok(match name {
        "none" => Adjacency::None,
        "boaem" => Adjacency::Boaem,
        "tiaem" => Adjacency::Tiaem {
            range: Default::default(),
            interpolation: Default::default(),
            max_levels: 6,
        },
        "volumetric" => Adjacency::Volumetric(chimes_renderer::VolumetricSettings {
            max_scatter_orders: 8,
        }),
        other => anyhow::bail!("--adjacency {other}: expected none, boaem, tiaem or volumetric"),
    })
}

/// One timed render: camera samples, rays, wall and CPU seconds.
struct Timing {
    samples: u64,
    rays: u64,
    wall_s: f64,
    cpu_s: f64,
}

/// Render `scene` with `n` threads, checking the image is finite.
fn time_render(scene: &Scene, s: &RenderSettings, n: usize) -> anyhow::Result<Timing> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(n).build()?;
    let mut checksum = 0.0f64;
    let cpu0 = process_cpu_seconds();
    let st = pool.install(|| {
        render(scene, s, &|_, _| {}, &mut |b: RowBlock| {
            checksum += b
                .radiance
                .iter()
                .step_by(97)
                .map(|&v| v as f64)
                .sum::<f64>();
            Ok(())
        })
    })?;
    let cpu_s = process_cpu_seconds() - cpu0;
    if !checksum.is_finite() {
        anyhow::bail!("non-finite radiance in the benchmark image");
    }
    Ok(Timing {
        samples: st.samples,
        rays: st.camera_rays + st.shadow_rays + st.bounce_rays,
        wall_s: st.trace_seconds,
        cpu_s,
    })
}

/// Run the benchmark.
pub fn run(args: Args) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let scene = synthetic_scene(args.dem, args.bands, 1)?;
    let build = t0.elapsed().as_secs_f64();
    println!(
        "scene: {} triangles (BVH build {:.2} s), {} bands, image {}×{} at {} spp, adjacency {}",
        scene.accel.len(),
        build,
        args.bands,
        args.size,
        args.size,
        args.spp,
        args.adjacency
    );
    let mut s = RenderSettings::new(args.size, args.size, 0.7, args.spp);
    s.adjacency = parse_adjacency(&args.adjacency)?;
    let all = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut threads = vec![all];
    if !args.skip_single && all > 1 {
        threads.insert(0, 1);
    }
    println!(
        "| threads | wall s | CPU s | Mrays/s | samples/s | samples/CPU-s | rays/sample | speed-up vs 1 thread |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut base = None;
    for &n in &threads {
        let t = time_render(&scene, &s, n)?;
        let sps = t.samples as f64 / t.wall_s;
        let b = *base.get_or_insert(sps);
        println!(
            "| {n} | {:.2} | {:.2} | {:.3} | {:.0} | {:.0} | {:.2} | {:.2} |",
            t.wall_s,
            t.cpu_s,
            t.rays as f64 / t.wall_s / 1e6,
            sps,
            t.samples as f64 / t.cpu_s.max(1e-9),
            t.rays as f64 / t.samples as f64,
            sps / b
        );
    }
    println!(
        "(the machine is shared: wall-clock rates fall with the load; samples per CPU-second do not)"
    );
    println!("peak RSS: {:.0} MB", peak_rss_mb());
    drop(scene);
    if !args.skip_peer {
        compare_with_mitsuba(&args, &threads)?;
    }
    Ok(())
}

/// Print one row of the peer table and return (samples per wall-second, samples per CPU-second).
fn peer_row(
    renderer: &str,
    threads: usize,
    samples: u64,
    wall_s: f64,
    cpu_s: f64,
    rays_per_sample: &str,
    peak_rss_mb: f64,
) -> (f64, f64) {
    let rate = (samples as f64 / wall_s, samples as f64 / cpu_s.max(1e-9));
    println!(
        "| {renderer} | {threads} | {wall_s:.2} | {cpu_s:.2} | {:.0} | {:.0} | {rays_per_sample} | {peak_rss_mb:.0} |",
        rate.0, rate.1
    );
    rate
}

/// What the Mitsuba driver prints (one JSON line).
#[derive(serde::Deserialize)]
struct PeerTiming {
    mitsuba: String,
    triangles: u64,
    threads: usize,
    samples: u64,
    wall_s: f64,
    cpu_s: f64,
    peak_rss_mb: f64,
    max_depth: u32,
    rr_depth: u32,
}

/// Run the Mitsuba driver; None (with a message) when it cannot run or fails.
fn run_peer(args: &Args, cmd: &mut std::process::Command) -> anyhow::Result<Option<PeerTiming>> {
    match cmd.output() {
        Ok(o) if o.status.success() => {
            let line = String::from_utf8_lossy(&o.stdout);
            Ok(Some(
                serde_json::from_str::<PeerTiming>(line.trim())
                    .with_context(|| format!("Mitsuba driver output {line:?}"))?,
            ))
        }
        Ok(o) => {
            let err = String::from_utf8_lossy(&o.stderr);
            println!(
                "Mitsuba not measured ({} {}): {}",
                args.python,
                args.peer_driver.display(),
                err.trim().lines().last().unwrap_or("no message")
            );
            Ok(None)
        }
        Err(e) => {
            println!("Mitsuba not measured: cannot run {}: {e}", args.python);
            Ok(None)
        }
    }
}

/// Write one array as `.npy`, atomically.
fn write_npy(array: &impl ndarray_npy::WriteNpyExt, path: &Path) -> anyhow::Result<()> {
    let mut f = chimes::io::atomic::AtomicFile::create(path)?;
    array
        .write_npy(f.writer())
        .with_context(|| format!("writing {}", path.display()))?;
    f.commit()?;
    Ok(())
}

/// The comparison: chimes and Mitsuba on the same mesh, camera, sample count and light set, each with
/// one thread and all threads; ratios of camera samples per CPU-second and per wall-second.
fn compare_with_mitsuba(args: &Args, threads: &[usize]) -> anyhow::Result<()> {
    let scene = peer_scene(args.dem, args.bands)?;
    let mesh = Mesh::terrain(&scene.dem, scene.z0_m);
    let dir = std::env::temp_dir().join(format!("chimes-bench-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let positions = ndarray::Array2::from_shape_vec(
        (mesh.positions.len(), 3),
        mesh.positions
            .iter()
            .flat_map(|p| [p.x, p.y, p.z])
            .collect(),
    )?;
    let faces = ndarray::Array2::from_shape_vec(
        (mesh.triangles.len(), 3),
        mesh.triangles.iter().flatten().copied().collect(),
    )?;
    let (pos_path, face_path) = (dir.join("positions.npy"), dir.join("faces.npy"));
    write_npy(&positions, &pos_path)?;
    write_npy(&faces, &face_path)?;
    let s = RenderSettings::new(args.size, args.size, 0.7, args.spp);
    // Mitsuba's max_depth counts path segments: the camera segment, then one per vertex that takes
    // next-event estimation; chimes's max_bounces counts the vertices after the first.
    let (max_depth, rr_depth) = (s.max_bounces + 2, s.rr_depth);
    let mu_s = 37.5f64.to_radians().cos();
    println!(
        "\npeer: the same {}-triangle terrain, {}×{} px at {} spp, one Lambertian material (ρ = {PEER_REFLECTANCE}), \
         sun + constant sky ({PEER_SKY_RADIANCE}); chimes carries {} bands, Mitsuba scalar_spectral a few wavelengths per sample",
        mesh.len(),
        args.size,
        args.size,
        args.spp,
        args.bands
    );
    println!(
        "same work per sample: {} surface vertices with next-event estimation at most (chimes max_bounces {} \
         = Mitsuba path max_depth {max_depth}); Russian roulette after vertex {rr_depth} with q = min(max \
         throughput, 0.95) in both (rr_depth {rr_depth}); per vertex one shadow ray (chimes: the sun, skipped \
         when the surface faces away; Mitsuba: one sampled emitter) and one continuation ray (chimes: sky or \
         cosine mixture; Mitsuba: BSDF sample); one camera ray per sample; box filter, {} spp, the same image",
        s.max_bounces + 1,
        s.max_bounces,
        args.spp
    );
    println!(
        "| renderer | threads | wall s | CPU s | samples/s | samples/CPU-s | rays/sample | peak RSS MB |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut rows = Vec::new();
    'threads: for &n in threads {
        let (mut best_c, mut best_p): (Option<Timing>, Option<PeerTiming>) = (None, None);
        for _ in 0..args.repeats.max(1) {
            let c = time_render(&scene, &s, n)?;
            if best_c.as_ref().is_none_or(|b| c.cpu_s < b.cpu_s) {
                best_c = Some(c);
            }
            let mut cmd = std::process::Command::new(&args.python);
            cmd.arg(&args.peer_driver)
                .args(["--positions", &pos_path.to_string_lossy()])
                .args(["--faces", &face_path.to_string_lossy()])
                .args([
                    "--size",
                    &args.size.to_string(),
                    "--spp",
                    &args.spp.to_string(),
                ])
                .args(["--pixel-gsd", &s.gsd_m.to_string()])
                .args(["--sensor-z", &scene.sensor_z().to_string()])
                .args(["--focus-z", &scene.focus_z.to_string()])
                .args(["--threads", &n.to_string()])
                .args(["--max-depth", &max_depth.to_string()])
                .args(["--rr-depth", &rr_depth.to_string()])
                .args(["--sun-zenith", "37.5", "--sun-azimuth", "199.88"])
                .args(["--sun-irradiance", &(1500.0 * 0.8 / mu_s).to_string()])
                .args(["--sky-radiance", &PEER_SKY_RADIANCE.to_string()])
                .args(["--reflectance", &PEER_REFLECTANCE.to_string()]);
            let Some(peer) = run_peer(args, &mut cmd)? else {
                break 'threads;
            };
            if (peer.max_depth, peer.rr_depth) != (max_depth, rr_depth) {
                anyhow::bail!(
                    "Mitsuba ran max_depth {} rr_depth {}, expected {max_depth} {rr_depth}",
                    peer.max_depth,
                    peer.rr_depth
                );
            }
            if best_p.as_ref().is_none_or(|b| peer.cpu_s < b.cpu_s) {
                best_p = Some(peer);
            }
        }
        let (Some(c), Some(peer)) = (best_c, best_p) else {
            break;
        };
        let c_rate = peer_row(
            "chimes",
            n,
            c.samples,
            c.wall_s,
            c.cpu_s,
            &format!("{:.2}", c.rays as f64 / c.samples as f64),
            peak_rss_mb(),
        );
        let p_rate = peer_row(
            &format!("Mitsuba {} ({} triangles)", peer.mitsuba, peer.triangles),
            peer.threads,
            peer.samples,
            peer.wall_s,
            peer.cpu_s,
            "not counted",
            peer.peak_rss_mb,
        );
        rows.push((n, c_rate.1 / p_rate.1, c_rate.0 / p_rate.0));
    }
    if args.repeats > 1 {
        println!(
            "(each row: the fastest by CPU time of {} renders)",
            args.repeats
        );
    }
    for (n, per_cpu, per_wall) in rows {
        println!(
            "chimes / Mitsuba, {n} thread(s): {per_cpu:.2}× samples per CPU-second, {per_wall:.2}× samples per wall-second"
        );
    }
    std::fs::remove_dir_all(&dir).ok();
    Ok(())
}
