//! The synthetic "Selene-like" scene of the demo (paper section 4.1, figure 9; fits/selene): a grass field
//! with dry patches and a soil track, a concrete hard target, two rows of trees (raised in the DEM), and
//! calibration panels — white 0.99, black 0.02 and two coloured ones — at 0.7 m GSD. Every spectrum comes
//! from the shipped library (`chimes::surfaces`); the layout is deterministic.
use crate::error::Result;
use crate::io::atomic::write_atomic;
use std::fmt::Write as _;
use std::path::Path;

/// Material classes of the scene: (id, name, library spectrum or a flat reflectance).
pub const CLASSES: [(u32, &str, &str); 9] = [
    (0, "grass", "prosail:grass_lawn_LAI5_sdr"),
    (1, "dry_grass", "prosail:grass_dry_LAI2_sdr"),
    (2, "concrete", "earthlib:concrete_tile_median"),
    (3, "trees", "usgs:Engelmann-Spruce_ES-Needls-1_ASDFRa_AREF"),
    (4, "white_panel", "flat:0.99"),
    (5, "black_panel", "flat:0.02"),
    (6, "paint_panel", "earthlib:paint_median"),
    (7, "jarosite_panel", "usgs:Jarosite_GDS24_Na_NIC4bbb_RREF"),
    (8, "soil", "prosail:soil_dry_prosail"),
];

/// A rectangular region of the scene (top-left row/col and size, pixels).
#[derive(Debug, Clone, PartialEq)]
pub struct Region {
    /// ROI name.
    pub name: String,
    /// Material label.
    pub material: String,
    /// Top-left row, column; rows, columns.
    pub rect: (usize, usize, usize, usize),
}

/// The generated scene.
#[derive(Debug, Clone)]
pub struct SceneLayout {
    /// Image size (square), pixels.
    pub size: usize,
    /// Ground sampling distance, m.
    pub gsd_m: f64,
    /// Terrain height (row-major), m above the datum.
    pub height_m: Vec<f64>,
    /// Class id (row-major).
    pub class: Vec<u32>,
    /// ROIs for the comparison (panels first: white, black, then the coloured ones).
    pub rois: Vec<Region>,
}

/// Build the scene for a `size × size` image (size ≥ 32).
pub fn layout(size: usize, gsd_m: f64) -> SceneLayout {
    let n = size.max(32);
    let f = |x: f64| (x * n as f64).round() as usize;
    let mut class = vec![0u32; n * n];
    let mut height = vec![0.0; n * n];
    for r in 0..n {
        for c in 0..n {
            // gentle slope across the field: 1 m at the west edge, 1.6 m at the east edge
            height[r * n + c] = 1.0 + 0.6 * c as f64 / n as f64;
            // dry patches: a smooth pattern
            let (x, y) = (c as f64 / n as f64, r as f64 / n as f64);
            if ((9.0 * x).sin() * (7.0 * y).cos() + 0.4 * (23.0 * x * y).sin()) > 0.75 {
                class[r * n + c] = 1;
            }
            // a diagonal soil track, 2 px wide
            if (r as i64 - (n as i64 - 1 - c as i64) / 2 - n as i64 / 3).abs() <= 1 {
                class[r * n + c] = 8;
            }
        }
    }
    let mut rois = Vec::new();
    let fill = |class: &mut Vec<u32>, (r0, c0, h, w): (usize, usize, usize, usize), id: u32| {
        for r in r0..(r0 + h).min(n) {
            for c in c0..(c0 + w).min(n) {
                class[r * n + c] = id;
            }
        }
    };
    // concrete hard target
    let conc = (f(0.40), f(0.55), f(0.22), f(0.28));
    fill(&mut class, conc, 2);
    rois.push(Region {
        name: "concrete".into(),
        material: "concrete".into(),
        rect: (conc.0 + 2, conc.1 + 2, conc.2 - 4, conc.3 - 4),
    });
    // two rows of trees along the north edge: Gaussian crowns 9–12 m high
    for (k, row) in [f(0.10), f(0.22)].into_iter().enumerate() {
        let mut cx = 3.0 + 2.0 * k as f64;
        while cx < n as f64 - 3.0 {
            let h = 9.0 + 3.0 * ((cx * 0.37).sin() * 0.5 + 0.5);
            for r in row.saturating_sub(4)..(row + 5).min(n) {
                for c in (cx as usize).saturating_sub(4)..(cx as usize + 5).min(n) {
                    let d2 = (r as f64 - row as f64).powi(2) + (c as f64 - cx).powi(2);
                    let z = h * (-d2 / (2.0 * 1.6f64.powi(2))).exp();
                    if z > 1.0 {
                        height[r * n + c] += z;
                        class[r * n + c] = 3;
                    }
                }
            }
            cx += 6.0;
        }
    }
    rois.push(Region {
        name: "trees".into(),
        material: "trees".into(),
        rect: (f(0.10) - 1, 2, 3, n - 4),
    });
    // calibration panels: 5 × 5 px each, inner 3 × 3 px as ROI
    let pr = f(0.72);
    for (k, (id, name)) in [(4, "white"), (5, "black"), (6, "paint"), (7, "jarosite")]
        .into_iter()
        .enumerate()
    {
        let pc = f(0.12) + 7 * k;
        fill(&mut class, (pr, pc, 5, 5), id);
        rois.insert(
            k,
            Region {
                name: name.into(),
                material: format!("{name}_panel"),
                rect: (pr + 1, pc + 1, 3, 3),
            },
        );
    }
    rois.push(Region {
        name: "grass".into(),
        material: "grass".into(),
        rect: (f(0.85), f(0.55), f(0.1), f(0.35)),
    });
    SceneLayout {
        size: n,
        gsd_m,
        height_m: height,
        class,
        rois,
    }
}

/// Resolve a class spectrum to reflectance on `grid_nm` (flat values and library spectra).
pub fn class_reflectance(spec: &str, grid_nm: &[f64]) -> Result<Vec<f64>> {
    if let Some(v) = spec.strip_prefix("flat:") {
        let v: f64 = v
            .parse()
            .map_err(|_| crate::ChimesError::invalid("class spectrum", format!("\"{spec}\"")))?;
        return Ok(vec![v; grid_nm.len()]);
    }
    Ok(crate::surfaces::spectrum(spec)?.interp_linear_clamped(grid_nm))
}

fn grid_csv<T: std::fmt::Display>(n: usize, v: &[T]) -> String {
    let mut s = String::new();
    for r in 0..n {
        let row: Vec<String> = (0..n).map(|c| v[r * n + c].to_string()).collect();
        s += &row.join(",");
        s.push('\n');
    }
    s
}

/// Write the scene files into `dir`: `dem.csv`, `classes.csv`, `library.csv` (400–2500 nm, 1 nm),
/// `rois.csv` (the `chimes compare` ROI format).
pub fn write_scene_files(scene: &SceneLayout, dir: &Path) -> Result<()> {
    let n = scene.size;
    let dem: Vec<String> = scene.height_m.iter().map(|h| format!("{h:.3}")).collect();
    write_atomic(dir.join("dem.csv"), grid_csv(n, &dem).as_bytes())?;
    write_atomic(
        dir.join("classes.csv"),
        grid_csv(n, &scene.class).as_bytes(),
    )?;
    let grid: Vec<f64> = (400..=2520).map(f64::from).collect();
    let cols: Vec<Vec<f64>> = CLASSES
        .iter()
        .map(|(_, _, s)| class_reflectance(s, &grid))
        .collect::<Result<_>>()?;
    let mut lib = String::from(
        "# chimes demo material library: reflectance (unitless); sources in luts/README.md\nwavelength_nm",
    );
    for (_, name, _) in CLASSES {
        lib += &format!(",{name}");
    }
    lib.push('\n');
    for (i, w) in grid.iter().enumerate() {
        let _ = write!(lib, "{w}");
        for c in &cols {
            let _ = write!(lib, ",{:.5}", c[i]);
        }
        lib.push('\n');
    }
    write_atomic(dir.join("library.csv"), lib.as_bytes())?;
    let mut rois = String::from("name,material,row,col,rows,cols\n");
    for r in &scene.rois {
        let (a, b, c, d) = r.rect;
        rois += &format!("{},{},{a},{b},{c},{d}\n", r.name, r.material);
    }
    write_atomic(dir.join("rois.csv"), rois.as_bytes())?;
    Ok(())
}

/// The scene TOML for one rendering: the scene files of `scene_dir` (relative to the TOML), one
/// atmosphere configuration (the embedded model; it gives its own sun), and the given render settings.
pub fn scene_toml(
    scene: &SceneLayout,
    scene_dir: &str,
    atmosphere_config: &str,
    sensor_altitude_m: f64,
    spp: u32,
    seed: u64,
    noise_snr: Option<f64>,
) -> String {
    let mut s = format!(
        "# chimes demo scene (synthetic, Selene-like)\n[terrain]\ndem = \"{scene_dir}/dem.csv\"\ngsd_m = {gsd}\nsensor_altitude_m = {sensor_altitude_m}\n\n\
         [bands]\npreset = \"hyspex\"\n\n[atmosphere]\nconfig = \"{atmosphere_config}\"\n\n\
         [materials]\nlibrary = \"{scene_dir}/library.csv\"\nmap = \"{scene_dir}/classes.csv\"\n",
        gsd = scene.gsd_m
    );
    for (id, name, _) in CLASSES {
        s += &format!("[[materials.class]]\nid = {id}\nspectrum = \"{name}\"\nname = \"{name}\"\n");
    }
    s += &format!("\n[render]\nspp = {spp}\nseed = {seed}\n");
    if let Some(snr) = noise_snr {
        s += &format!("\n[noise]\nkind = \"snr\"\nsnr = {snr}\n");
    }
    s += "\n[output]\naux = false\n";
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_has_panels_target_and_trees() {
        let s = layout(48, 0.7);
        assert_eq!(s.height_m.len(), 48 * 48);
        let count = |id: u32| s.class.iter().filter(|&&c| c == id).count();
        assert_eq!(count(4), 25);
        assert_eq!(count(5), 25);
        assert!(count(2) > 50 && count(3) > 20 && count(0) > 500);
        // ROIs lie inside their material
        for r in &s.rois[..4] {
            let (r0, c0, h, w) = r.rect;
            let want = CLASSES.iter().find(|c| c.1 == r.material).unwrap().0;
            for y in r0..r0 + h {
                for x in c0..c0 + w {
                    assert_eq!(s.class[y * 48 + x], want, "{}", r.name);
                }
            }
        }
        let max_h = s.height_m.iter().copied().fold(0.0, f64::max);
        assert!(max_h > 8.0 && max_h < 15.0, "{max_h}");
    }
}
