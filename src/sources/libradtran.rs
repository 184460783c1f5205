//! libRadtran `uvspec` output written with `output_user` (default columns `lambda zout edir edn eup uu`),
//! two runs at surface albedo 0 and 1, each with `zout sur <sensor> toa`. The input template is in
//! `docs/rt-sources.md`.
//!
//! Recipe (eq. 11; gas absorption folded into the transmittances): Eg(0) = edir + edn at the surface
//! (albedo 0); s = 1 − Eg(0)/Eg(1) since Eg(ρ) = Eg(0)/(1 − sρ); E0 = edir(toa)/μs; Lp = uu(sensor, albedo 0);
//! τ·Eg(0)/π = (uu(sensor, 1) − Lp)(1 − s); the direct ground→sensor transmittance follows from the beam
//! between the two levels, τb = μs ln(edir(sensor)/edir(sur)), τdir = exp(−τb/μv).
use super::text::{Loc, parse_num, read_text, tokens};
use super::{ImportedSource, Provenance, Terms};
use crate::error::{ChimesError, Result};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Options of a libRadtran import.
#[derive(Debug, Clone)]
pub struct UvspecOptions {
    /// `output_user` column list as in the input file.
    pub columns: Vec<String>,
    /// Solar zenith angle (`sza`), degrees.
    pub solar_zenith_deg: f64,
    /// View zenith angle, degrees (uvspec `umu` = +cos θv for a downward-looking sensor: libRadtran's umu > 0
    /// is upwelling radiance, umu < 0 the sky looking up).
    pub view_zenith_deg: f64,
    /// Factor from the output's irradiance unit to W m⁻² µm⁻¹ (1 for mW m⁻² nm⁻¹, the unit of libRadtran's
    /// bundled solar spectra; 1000 for W m⁻² nm⁻¹).
    pub unit_factor: f64,
    /// Levels in output order when `zout` is not a column (km; e.g. `[0.0, 0.944, 120.0]`).
    pub levels_km: Option<Vec<f64>>,
}

impl Default for UvspecOptions {
    fn default() -> Self {
        Self {
            columns: ["lambda", "zout", "edir", "edn", "eup", "uu"]
                .map(String::from)
                .to_vec(),
            solar_zenith_deg: 0.0,
            view_zenith_deg: 0.0,
            unit_factor: 1.0,
            levels_km: None,
        }
    }
}

/// One row: values at one wavelength and level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    pub edir: f64,
    pub edn: f64,
    pub eup: f64,
    pub uu: f64,
}

/// A parsed run: wavelength (nm) → level (km, as printed ×1000 rounded, for keying) → row.
#[derive(Debug, Clone, Default)]
pub struct UvspecRun {
    pub source: PathBuf,
    pub rows: BTreeMap<(i64, i64), Row>,
}

fn key(x: f64) -> i64 {
    (x * 1.0e6).round() as i64
}

/// Parse one uvspec output.
pub fn parse(path: &Path, text: &str, opts: &UvspecOptions) -> Result<UvspecRun> {
    let cols: Vec<String> = opts
        .columns
        .iter()
        .map(|c| c.to_ascii_lowercase())
        .collect();
    let pos = |n: &str| cols.iter().position(|c| c == n);
    let need = |n: &str| {
        pos(n).ok_or_else(|| {
            ChimesError::invalid(
                "output_user",
                format!("the column list must contain \"{n}\""),
            )
        })
    };
    let (il, ied, ien, ieu, iuu) = (
        need("lambda")?,
        need("edir")?,
        need("edn")?,
        need("eup")?,
        need("uu")?,
    );
    let iz = pos("zout");
    if iz.is_none() && opts.levels_km.is_none() {
        return Err(ChimesError::invalid(
            "output_user",
            "without a zout column, give the output levels (--zout)",
        ));
    }
    let mut run = UvspecRun {
        source: path.to_path_buf(),
        ..UvspecRun::default()
    };
    let mut count_per_lambda: BTreeMap<i64, usize> = BTreeMap::new();
    for (i, line) in text.lines().enumerate() {
        let toks = tokens(line);
        if toks.is_empty() || line.trim_start().starts_with('#') {
            continue;
        }
        let loc = Loc::new(path, i + 1);
        // `uu` may hold several values (umu × phi); it must then be the last column.
        if toks.len() < cols.len() || (toks.len() > cols.len() && iuu != cols.len() - 1) {
            return Err(loc.err(
                cols.get(toks.len()).map_or("uu", |s| s),
                format!(
                    "expected {} columns ({}), found {}",
                    cols.len(),
                    cols.join(" "),
                    toks.len()
                ),
            ));
        }
        let v = |j: usize| parse_num(toks[j], &loc, &cols[j]);
        let lambda = v(il)?;
        if lambda <= 0.0 {
            return Err(loc.err("lambda", format!("non-positive wavelength {lambda}")));
        }
        let z = match iz {
            Some(j) => v(j)?,
            None => {
                let c = count_per_lambda.entry(key(lambda)).or_insert(0);
                let levels = opts.levels_km.as_deref().unwrap_or(&[]);
                let z = *levels.get(*c).ok_or_else(|| {
                    loc.err(
                        "zout",
                        format!(
                            "more rows at {lambda} nm than the {} levels given",
                            levels.len()
                        ),
                    )
                })?;
                *c += 1;
                z
            }
        };
        let f = opts.unit_factor;
        let row = Row {
            edir: v(ied)? * f,
            edn: v(ien)? * f,
            eup: v(ieu)? * f,
            uu: v(iuu)? * f,
        };
        if run.rows.insert((key(lambda), key(z)), row).is_some() {
            return Err(loc.err(
                "zout",
                format!("repeated wavelength {lambda} nm at level {z} km"),
            ));
        }
    }
    if run.rows.is_empty() {
        return Err(Loc::new(path, 0).err("lambda", "no data rows"));
    }
    Ok(run)
}

/// Read one uvspec output file.
pub fn read(path: &Path, opts: &UvspecOptions) -> Result<UvspecRun> {
    parse(path, &read_text(path)?, opts)
}

/// Terms from the albedo-0 and albedo-1 runs.
pub fn terms(
    a0: &UvspecRun,
    a1: &UvspecRun,
    opts: &UvspecOptions,
    prov: &mut Provenance,
) -> Result<Terms> {
    let mu_s = opts.solar_zenith_deg.to_radians().cos();
    let mu_v = opts.view_zenith_deg.to_radians().cos();
    let levels: Vec<i64> = {
        let mut l: Vec<i64> = a0.rows.keys().map(|k| k.1).collect();
        l.sort();
        l.dedup();
        l
    };
    if levels.len() < 2 {
        return Err(ChimesError::invalid(
            "zout",
            "need the levels sur and toa (and the sensor level when it is inside the atmosphere)",
        ));
    }
    let (sur, toa) = (levels[0], levels[levels.len() - 1]);
    let sensor = if levels.len() >= 3 { levels[1] } else { toa };
    let lambdas: Vec<i64> = {
        let mut l: Vec<i64> = a0.rows.keys().map(|k| k.0).collect();
        l.dedup();
        l
    };
    let mut t = Terms {
        mu_sun: mu_s,
        mu_view: mu_v,
        ..Terms::default()
    };
    let mut worst_energy = 0.0_f64;
    for &l in &lambdas {
        let get = |r: &UvspecRun, z: i64, which: &str| {
            r.rows.get(&(l, z)).copied().ok_or_else(|| {
                ChimesError::invalid(
                    "uvspec runs",
                    format!(
                        "{}: no row at {} nm, level {} km ({which})",
                        r.source.display(),
                        l as f64 * 1e-6,
                        z as f64 * 1e-6
                    ),
                )
            })
        };
        let (s0, s1) = (get(a0, sur, "surface")?, get(a1, sur, "surface")?);
        let (v0, v1) = (get(a0, sensor, "sensor")?, get(a1, sensor, "sensor")?);
        let top = get(a0, toa, "toa")?;
        let eg0 = s0.edir + s0.edn;
        let eg1 = s1.edir + s1.edn;
        if eg0 <= 0.0 || eg1 <= 0.0 || top.edir <= 0.0 {
            return Err(ChimesError::Numerical(format!(
                "uvspec: zero irradiance at {} nm",
                l as f64 * 1e-6
            )));
        }
        worst_energy = worst_energy.max((s1.eup / eg1 - 1.0).abs());
        let s = 1.0 - eg0 / eg1;
        let e0 = top.edir / mu_s;
        let a = (v1.uu - v0.uu) * (1.0 - s);
        let tau_b = if s0.edir > 0.0 && v0.edir > 0.0 {
            mu_s * (v0.edir / s0.edir).ln()
        } else {
            f64::INFINITY
        };
        let t_dir_up = (-tau_b / mu_v).exp();
        t.wavelength_nm.push(l as f64 * 1e-6);
        t.e_toa_w_m2_um.push(e0);
        t.t_dir_down.push(s0.edir / (mu_s * e0));
        t.t_dif_down.push(s0.edn / (mu_s * e0));
        t.path_radiance_w_m2_sr_um.push(v0.uu);
        t.spherical_albedo.push(s);
        t.t_dir_up.push(t_dir_up);
        t.t_dif_up.push(PI * a / eg0 - t_dir_up);
    }
    prov.notes.push(format!(
        "libRadtran recipe (albedo 0 and 1); energy check eup(sur, albedo 1)/Eg(1) − 1: max {worst_energy:.2e}"
    ));
    Ok(t)
}

/// Import the albedo-0 and albedo-1 uvspec outputs.
pub fn import(albedo0: &Path, albedo1: &Path, opts: &UvspecOptions) -> Result<ImportedSource> {
    let (a0, a1) = (read(albedo0, opts)?, read(albedo1, opts)?);
    let mut prov = Provenance {
        program: "libRadtran uvspec (output_user)".into(),
        files: vec![albedo0.display().to_string(), albedo1.display().to_string()],
        ..Provenance::default()
    };
    let spectrum = terms(&a0, &a1, opts, &mut prov)?.into_spectrum(&mut prov)?;
    Ok(ImportedSource {
        name: format!("libradtran:{}", albedo0.display()),
        spectrum,
        provenance: prov,
        sky: None,
    })
}

/// Write `t` as the uvspec output of the run at albedo `rho` (levels sur = 0, sensor, toa = 120 km),
/// columns `lambda zout edir edn eup uu`, mW m⁻² nm⁻¹ (= W m⁻² µm⁻¹).
pub fn write(t: &Terms, rho: f64, sensor_km: f64) -> String {
    let mut o = String::new();
    for i in 0..t.wavelength_nm.len() {
        let mu_e0 = t.mu_sun * t.e_toa_w_m2_um[i];
        let s = t.spherical_albedo[i];
        let edir = mu_e0 * t.t_dir_down_total(i);
        let eg = (mu_e0 * (t.t_dir_down_total(i) + t.t_dif_down_total(i))) / (1.0 - s * rho);
        let tau_b = -t.mu_view * t.t_dir_up_total(i).ln();
        let edir_sensor = edir * (tau_b / t.mu_sun).exp();
        let uu = t.path_radiance_w_m2_sr_um[i] + t.ground_term(i) * rho / (1.0 - s * rho);
        let rows = [
            (0.0, edir, eg - edir, rho * eg, rho * eg / PI),
            (
                sensor_km,
                edir_sensor,
                0.8 * (eg - edir),
                0.9 * rho * eg + 1.0,
                uu,
            ),
            (120.0, mu_e0, 0.0, 0.5 * rho * eg + 2.0, 0.5 * uu),
        ];
        for (z, a, b, c, d) in rows {
            let _ = writeln!(
                o,
                "{:10.4} {z:9.4} {a:14.7e} {b:14.7e} {c:14.7e} {d:14.7e}",
                t.wavelength_nm[i]
            );
        }
    }
    o
}

/// The documented uvspec input template (placeholders in braces).
pub const INPUT_TEMPLATE: &str = "\
# chimes: libRadtran uvspec input, run once with albedo 0 and once with albedo 1
atmosphere_file ../data/atmmod/{afgl}.dat      # afglms, afglt, afglss, …
source solar ../data/solar_flux/kurudz_1.0nm.dat   # mW m-2 nm-1
day_of_year {doy}
wavelength {start_nm} {end_nm}
mol_abs_param reptran fine
mol_modify H2O {h2o_mm} MM
mol_modify O3 {o3_du} DU
mixing_ratio CO2 {co2_ppm}
aerosol_default
aerosol_set_tau_at_wvl 550 {aot550}
altitude {ground_km}
sza {sza_deg}
phi0 {saa_deg}
umu {cos_vza}             # positive: looking down at the ground (umu < 0 looks up)
phi {vaa_deg}
albedo {albedo}           # 0 in the first run, 1 in the second
zout sur {sensor_km_above_ground} toa
rte_solver disort
number_of_streams 16
output_user lambda zout edir edn eup uu
";
