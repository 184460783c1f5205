//! MODTRAN `.chn` channel file (MODTRAN 6 / 5.3 layout): one line per sensor channel with band-integrated
//! radiances (W sr⁻¹ cm⁻²), the equivalent width, and the atmospheric-correction coefficients A (direct) and
//! B (diffuse) relative to cos(θs)·E0/π, the spherical albedo at the ground and the sensor-path
//! transmittance. Columns are fixed by position (26 numbers, then the channel description).
use super::super::Terms;
use super::super::text::{Loc, parse_num, read_text, tokens};
use crate::error::Result;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Number of numeric columns in a MODTRAN 6 `.chn` line.
pub const NUMERIC_COLUMNS: usize = 26;

/// Column names (for error messages), in file order.
pub const NAMES: [&str; NUMERIC_COLUMNS] = [
    "spectral moment (nm)",
    "LOS no.",
    "channel no.",
    "spectral radiance per cm-1",
    "spectral radiance per nm",
    "brightness temp",
    "channel radiance",
    "equivalent width (cm-1)",
    "equivalent width (nm)",
    "spectral minimum (nm)",
    "spectral maximum (nm)",
    "thermal emission",
    "thermal scatter",
    "transm ground emission",
    "path multiple scat solar",
    "path single scat solar",
    "total transm grnd reflect",
    "direct transm grnd reflect",
    "cossun times TOA_SUN/pi",
    "transm solar los+sun path",
    "transm solar to sensor",
    "A, direct reflectance coefficient",
    "B, diffuse reflectance coefficient",
    "spherical albedo at ground",
    "sensor path transm",
    "surface directional emissivity",
];

/// Per-channel values in chimes units (per µm densities = band integral / equivalent width).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Chn {
    pub source: PathBuf,
    pub wavelength_nm: Vec<f64>,
    pub equivalent_width_nm: Vec<f64>,
    /// At-sensor radiance minus ground-reflected and ground-emitted radiance, W m⁻² sr⁻¹ µm⁻¹
    /// (the path radiance Lp when the run's albedo is 0).
    pub path_radiance_w_m2_sr_um: Vec<f64>,
    /// μs·E0/π, W m⁻² sr⁻¹ µm⁻¹.
    pub mu_e0_over_pi_w_m2_sr_um: Vec<f64>,
    pub a_direct: Vec<f64>,
    pub b_diffuse: Vec<f64>,
    pub spherical_albedo: Vec<f64>,
    pub sensor_path_transmittance: Vec<f64>,
    pub description: Vec<String>,
}

/// Parse a `.chn` text.
pub fn parse(path: &Path, text: &str) -> Result<Chn> {
    let lines: Vec<&str> = text.lines().collect();
    let dash = lines
        .iter()
        .position(|l| l.trim_start().starts_with("----"))
        .ok_or_else(|| {
            Loc::new(path, 0).err(
                "header",
                "no dashed separator line under the column headers: not a MODTRAN .chn",
            )
        })?;
    let mut c = Chn {
        source: path.to_path_buf(),
        ..Chn::default()
    };
    for (i, line) in lines.iter().enumerate().skip(dash + 1) {
        let toks = tokens(line);
        if toks.is_empty() {
            continue;
        }
        let loc = Loc::new(path, i + 1);
        if toks.len() < NUMERIC_COLUMNS {
            return Err(loc.err(
                NAMES[toks.len().min(NUMERIC_COLUMNS - 1)],
                format!(
                    "{} fields, expected {NUMERIC_COLUMNS} numbers (MODTRAN 6 layout with the A/B/spherical-albedo columns); older .chn files lack them — use the tape7/.acd recipe instead",
                    toks.len()
                ),
            ));
        }
        let v: Vec<f64> = toks[..NUMERIC_COLUMNS]
            .iter()
            .zip(NAMES)
            .map(|(t, n)| parse_num(t, &loc, n))
            .collect::<Result<_>>()?;
        let eqw = v[8];
        if eqw <= 0.0 {
            return Err(loc.err(
                NAMES[8],
                format!("equivalent width must be positive, found {eqw}"),
            ));
        }
        let f = 1.0e7 / eqw; // W sr-1 cm-2 (band) → W m-2 sr-1 µm-1
        c.wavelength_nm.push(v[0]);
        c.equivalent_width_nm.push(eqw);
        c.path_radiance_w_m2_sr_um.push((v[6] - v[16] - v[13]) * f);
        c.mu_e0_over_pi_w_m2_sr_um.push(v[18] * f);
        c.a_direct.push(v[21]);
        c.b_diffuse.push(v[22]);
        c.spherical_albedo.push(v[23]);
        c.sensor_path_transmittance.push(v[24]);
        c.description.push(toks[NUMERIC_COLUMNS..].join(" "));
    }
    if c.wavelength_nm.is_empty() {
        return Err(Loc::new(path, dash + 1).err(NAMES[0], "no channel lines"));
    }
    if c.wavelength_nm.windows(2).any(|w| w[1] <= w[0]) {
        return Err(
            Loc::new(path, 0).err(NAMES[0], "channels must be listed in increasing wavelength")
        );
    }
    Ok(c)
}

/// Read a `.chn` file.
pub fn read(path: &Path) -> Result<Chn> {
    parse(path, &read_text(path)?)
}

/// Write `t` as the `.chn` of an albedo-0 run, one channel per wavelength of equivalent width `eqw_nm`.
/// The embedded model does not split the path radiance into orders of scattering: all of it goes in
/// "path multiple scat solar" and "path single scat solar" is 0, so their sum is the path radiance; the
/// thermal columns are 0 (no emission is modelled below 2.5 µm).
pub fn write(t: &Terms, eqw_nm: f64) -> String {
    let mut o = String::new();
    let _ = writeln!(
        o,
        "\n1ST SPECTRAL  LOS CHAN  … (MODTRAN 6 channel file layout, written by chimes)"
    );
    let _ = writeln!(o, "(NANOMETERS)  NO.  NO.  ...");
    let _ = writeln!(o, "------------  ---  ---  -------------");
    for i in 0..t.wavelength_nm.len() {
        let nm = t.wavelength_nm[i];
        let g = 1.0e-7 * eqw_nm; // W m-2 sr-1 µm-1 → band W sr-1 cm-2
        let mu_e0_pi = t.mu_sun * t.e_toa_w_m2_um[i] / PI;
        let lp = t.path_radiance_w_m2_sr_um[i];
        let a = t.ground_term_direct(i) / mu_e0_pi;
        let b = (t.ground_term(i) - t.ground_term_direct(i)) / mu_e0_pi;
        let eqw_cm1 = 1.0e7 / (nm - eqw_nm / 2.0) - 1.0e7 / (nm + eqw_nm / 2.0);
        let _ = writeln!(
            o,
            "{nm:12.5} {:4} {:4} {:14.6E} {:14.6E} {:9.3} {:14.6E} {eqw_cm1:10.4} {eqw_nm:10.4} {:10.4} {:10.4} {:14.6E} {:14.6E} {:14.6E} {:14.6E} {:14.6E} {:14.6E} {:14.6E} {:14.6E} {:14.6E} {:14.6E} {a:11.7} {b:11.7} {:11.7} {:11.7} {:11.7}  BAND-{}",
            1,
            i + 1,
            lp * g / eqw_cm1,
            lp * g / eqw_nm,
            0.0,
            lp * g,
            nm - eqw_nm / 2.0,
            nm + eqw_nm / 2.0,
            0.0,
            0.0,
            0.0,
            lp * g,
            0.0,
            0.0,
            0.0,
            mu_e0_pi * g,
            0.0,
            0.0,
            t.spherical_albedo[i],
            t.t_dir_up_total(i),
            1.0,
            i + 1
        );
    }
    o
}
