//! `chimes compare` through the binary on small ENVI cubes with known answers, and the batch runner
//! driving `compare` tasks: sharded and unsharded runs give the same files.
use chimes::io::envi::{DataType, EnviCube, EnviHeader, Interleave, write_cube_bip};
use std::path::Path;
mod cli_common;
use cli_common::{chimes_in as chimes, text};

const B: usize = 8;

/// A 6 × 5 cube, float64 BIL, `10 + r + c/2 + 0.4 b + offset` (slope 0.4 per band).
fn write_cube(path: &Path, offset: f64, (rows, cols, bands): (usize, usize, usize)) {
    let mut h = EnviHeader::new(cols, rows, bands, DataType::F64, Interleave::Bil);
    h.wavelength_nm = Some(
        (0..bands)
            .map(|b| 500.0 + 50.0 * b as f64 * (B - 1) as f64 / (bands - 1) as f64)
            .collect(),
    );
    let mut data = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            for b in 0..bands {
                let x = b as f64 * (B - 1) as f64 / (bands - 1) as f64;
                data.push(
                    10.0 + r as f64
                        + 0.5 * c as f64
                        + 0.4 * x
                        + offset
                        + 0.1 * ((r * cols + c) as f64 * (b as f64 + 1.0)).sin(),
                );
            }
        }
    }
    write_cube_bip(path, h, &data).unwrap();
}

fn setup(dir: &Path) {
    write_cube(&dir.join("gt.hdr"), 0.0, (6, 5, B));
    write_cube(&dir.join("sim.hdr"), 0.25, (6, 5, B));
    std::fs::write(
        dir.join("rois.csv"),
        "name,material,row,col,rows,cols\nROI 1,grass,0,0,3,3\nROI 2,concrete,3,1,3,4\n",
    )
    .unwrap();
}

#[test]
fn compare_prints_l1_and_table_and_writes_files() {
    let d = tempfile::tempdir().unwrap();
    setup(d.path());
    let o = chimes(
        d.path(),
        &[
            "compare",
            "sim.hdr",
            "gt.hdr",
            "--rois",
            "rois.csv",
            "--out",
            "cmp",
            "--sim-name",
            "BOAEM",
        ],
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    // l1 = B × 0.25 = 2 at every pixel
    assert!(
        t.contains("ℓ1-norm error range [2.0000 2.0000], mean error [2.0000]"),
        "{t}"
    );
    assert!(t.contains("| ROI 2 | concrete | 12 |"), "{t}");
    for f in [
        "l1_map.png",
        "l1_map.hdr",
        "rois.csv",
        "rois.md",
        "roi_mean_roi_1.png",
        "scene_eigen.png",
        "roi_eigen_roi_2.png",
        "eigen.csv",
        "summary.json",
        "compare.md",
        "compare.html",
    ] {
        assert!(d.path().join("cmp").join(f).is_file(), "{f} missing; {t}");
    }
    let l1 = EnviCube::open(d.path().join("cmp/l1_map.hdr")).unwrap();
    assert_eq!(l1.shape(), (6, 5, 1));
    assert!((l1.get(5, 4, 0) - 2.0).abs() < 1e-6);
}

#[test]
fn mismatched_cubes_are_refused_or_resampled() {
    let d = tempfile::tempdir().unwrap();
    setup(d.path());
    // same extent, twice the bands on the same wavelength range
    write_cube(&d.path().join("fine.hdr"), 0.25, (6, 5, 2 * B - 1));
    let o = chimes(d.path(), &["compare", "fine.hdr", "gt.hdr", "--out", "x"]);
    let t = text(&o);
    assert!(!o.status.success());
    assert_eq!(t.lines().count(), 1, "{t}");
    assert!(
        t.contains("fine.hdr")
            && t.contains("gt.hdr")
            && t.contains("15 bands vs 8 bands")
            && t.contains("--resample"),
        "{t}"
    );
    assert!(!d.path().join("x/summary.json").exists());
    let o = chimes(
        d.path(),
        &["compare", "fine.hdr", "gt.hdr", "--out", "x", "--resample"],
    );
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("resampling"));
    let o = chimes(
        d.path(),
        &[
            "compare",
            "sim.hdr",
            "gt.hdr",
            "--out",
            "y",
            "--rois",
            "missing.csv",
        ],
    );
    assert!(
        !o.status.success() && text(&o).contains("missing.csv"),
        "{}",
        text(&o)
    );
    std::fs::write(
        d.path().join("big.csv"),
        "name,material,row,col,rows,cols\nedge,grass,4,4,3,3\n",
    )
    .unwrap();
    let o = chimes(
        d.path(),
        &[
            "compare", "sim.hdr", "gt.hdr", "--out", "y", "--rois", "big.csv",
        ],
    );
    assert!(
        !o.status.success() && text(&o).contains("edge") && text(&o).contains("outside"),
        "{}",
        text(&o)
    );
}

#[test]
fn batch_of_compare_tasks_sharded_equals_unsharded() {
    let manifest = r#"
out_dir = "runs"
[[scenario]]
name = "offsets"
command = "compare"
args = ["{sim}", "gt.hdr", "--rois", "rois.csv", "--out", "{out}", "--sim-name", "{sim}", "--quiet"]
matrix = { sim = ["sim.hdr", "sim2.hdr", "sim3.hdr"] }
"#;
    let mut trees = Vec::new();
    for shards in [1usize, 2] {
        let d = tempfile::tempdir().unwrap();
        setup(d.path());
        write_cube(&d.path().join("sim2.hdr"), -0.5, (6, 5, B));
        write_cube(&d.path().join("sim3.hdr"), 1.0, (6, 5, B));
        std::fs::write(d.path().join("batch.toml"), manifest).unwrap();
        let o = chimes(d.path(), &["batch", "plan", "batch.toml"]);
        assert!(o.status.success(), "{}", text(&o));
        for i in 0..shards {
            let s = format!("{i}/{shards}");
            let o = chimes(d.path(), &["batch", "run", "tasks.jsonl", "--shard", &s]);
            assert!(o.status.success(), "{}", text(&o));
        }
        let o = chimes(d.path(), &["batch", "run", "tasks.jsonl"]);
        assert!(text(&o).contains("0 ran, 3 skipped"), "{}", text(&o));
        // every file except the run record (it holds wall times)
        let mut files = std::collections::BTreeMap::new();
        for task in std::fs::read_dir(d.path().join("runs")).unwrap() {
            let task = task.unwrap().path();
            for f in std::fs::read_dir(&task).unwrap() {
                let f = f.unwrap().path();
                let name = f.file_name().unwrap().to_string_lossy().to_string();
                if name != "run.json" {
                    files.insert(
                        format!("{}/{name}", task.file_name().unwrap().to_string_lossy()),
                        std::fs::read(&f).unwrap(),
                    );
                }
            }
        }
        trees.push((d, files));
    }
    assert_eq!(
        trees[0].1.len(),
        3 * 17,
        "{:?}",
        trees[0].1.keys().collect::<Vec<_>>()
    );
    assert_eq!(trees[0].1, trees[1].1);
}

#[test]
fn bands_marked_bad_in_bbl_are_left_out() {
    // The simulation is the ground truth + 0.25 in every band except band 3, which is off by 100 but
    // flagged bad in the ground truth's bbl: the l1 of eq. A2 is then (B − 1) × 0.25 at every pixel.
    let d = tempfile::tempdir().unwrap();
    setup(d.path());
    let gt = EnviCube::open(d.path().join("gt.hdr")).unwrap();
    let sim = EnviCube::open(d.path().join("sim.hdr")).unwrap();
    let (rows, cols, bands) = gt.shape();
    let mut data = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            for b in 0..bands {
                data.push(sim.get(r, c, b) + if b == 3 { 100.0 } else { 0.0 });
            }
        }
    }
    let mut h = sim.header.clone();
    h.interleave = Interleave::Bip;
    write_cube_bip(d.path().join("bad.hdr"), h, &data).unwrap();
    let mut gdata = Vec::new();
    for r in 0..rows {
        for c in 0..cols {
            for b in 0..bands {
                gdata.push(gt.get(r, c, b));
            }
        }
    }
    let mut h = gt.header.clone();
    h.interleave = Interleave::Bip;
    h.bbl = Some((0..bands).map(|b| b != 3).collect());
    write_cube_bip(d.path().join("gt_bbl.hdr"), h, &gdata).unwrap();
    let o = chimes(
        d.path(),
        &[
            "compare",
            "bad.hdr",
            "gt_bbl.hdr",
            "--out",
            "c",
            "--eigen",
            "2",
        ],
    );
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    let want = format!("mean error [{:.4}]", (B - 1) as f64 * 0.25);
    assert!(t.contains(&want) && t.contains("bbl"), "{t}");
    // Without the bbl the bad band dominates.
    let o = chimes(
        d.path(),
        &[
            "compare", "bad.hdr", "gt.hdr", "--out", "c2", "--eigen", "2",
        ],
    );
    assert!(!text(&o).contains(&want), "{}", text(&o));
}
