//! Shared helpers of the fit tests: a small stand-in scenario written into a temporary directory.
#![allow(dead_code)]
use std::path::{Path, PathBuf};

/// Band table: 207 Gaussian bands 420–2480 nm, FWHM 10 nm.
pub fn write_bands(dir: &Path) -> PathBuf {
    let mut s = String::from("centre_nm,fwhm_nm\n");
    for i in 0..207 {
        s.push_str(&format!("{},10\n", 420 + 10 * i));
    }
    let p = dir.join("bands.csv");
    std::fs::write(&p, s).unwrap();
    p
}

/// A stand-in scenario with white/black panels and the given `[[free]]` blocks and extra top-level text.
pub fn scenario(dir: &Path, free: &str, extra_top: &str, panel_extra: &str, fit: &str) -> PathBuf {
    write_bands(dir);
    let text = format!(
        r#"{extra_top}
[geometry]
solar_zenith_deg = 37.5
solar_azimuth_deg = 199.88
sensor_altitude_km = 0.944
ground_altitude_km = 0.001

[atmosphere]
profile = "sas"

[aerosol]
model = "continental"
aot550 = 0.1

[cloud]
base_km = 0.61
thickness_km = 0.024
liquid_water_g_m3 = 0.22
effective_radius_um = 8.33

[spectral]
start_nm = 400.0
end_nm = 2500.0
step_nm = 2.0

[sensor]
bands = "bands.csv"
noise = {{ kind = "snr", snr = 200.0 }}

[[panel]]
name = "white"
reflectance = 0.99
measured = "white.csv"
{panel_extra}

[[panel]]
name = "black"
reflectance = 0.02
measured = "black.csv"
{panel_extra}

{free}

[fit]
{fit}

[forward]
model = "standin"
"#
    );
    let p = dir.join("fit.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// `[[free]]` block.
pub fn free(name: &str, min: f64, max: f64, start: f64) -> String {
    format!("[[free]]\nname = \"{name}\"\nmin = {min}\nmax = {max}\nstart = {start}\n")
}

/// The (Cw, AOT550) scenario most fit tests share: Cw ∈ [0.01, 0.25] (start 0.1), AOT ∈ [0, 0.5] (start
/// 0.3), with noise-free panels synthesized at `truth = [Cw, AOT]`.
pub fn cw_aot_scenario(dir: &Path, truth: [f64; 2]) -> PathBuf {
    let f =
        free("cloud.liquid_water_g_m3", 0.01, 0.25, 0.1) + &free("aerosol.aot550", 0.0, 0.5, 0.3);
    let path = scenario(dir, &f, "", "", "");
    chimes::fit::scenario::synthesize(
        &path,
        &[
            ("cloud.liquid_water_g_m3".into(), truth[0]),
            ("aerosol.aot550".into(), truth[1]),
        ],
        None,
        1,
    )
    .unwrap();
    path
}

/// A LUT axis of `n` evenly spaced nodes from `lo` to `hi` (unit "1").
pub fn axis(name: &str, lo: f64, hi: f64, n: usize) -> chimes::lut::Axis {
    chimes::lut::Axis {
        name: name.into(),
        unit: "1".into(),
        values: (0..n)
            .map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64)
            .collect(),
    }
}
