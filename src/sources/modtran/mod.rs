//! MODTRAN outputs as an atmosphere source: legacy `tape7`/`.7sc` (IEMSCT-dependent columns), MODTRAN 6
//! JSON and CSV spectral output, the `.acd` atmospheric-correction file and the `.chn` channel file.
//!
//! The recipe (paper eq. 11; `docs/rt-sources.md`): three IEMSCT = 2 runs at surface albedo 0, 0.5 and 1
//! give Lp, A = τ·Eg(0)/π and s ([`super::albedo_recipe`]); the direct line-of-sight transmittance
//! (TOT_TRANS or the `.acd`) and the directly transmitted ground-reflected radiance (DRCT_RFLT) split A
//! into Eg(0) and τ = τdir + τdif; the `.acd` (or an IEMSCT = 3 run at the ground) splits Eg(0) into direct
//! and diffuse. Two runs suffice when the `.acd` gives s; the MODTRAN 6 `.chn` of one albedo-0 run gives
//! everything band-averaged. MODTRAN does not separate gas absorption, so it is folded into the
//! transmittances (`t_gas_* = 1`).
pub mod acd;
pub mod chn;
pub mod columns;
pub mod csv;
pub mod json;
pub mod sky;
pub mod tape7;

use super::albedo_recipe::{solve_three_albedos, solve_two_albedos};
use super::{ImportedSource, Provenance, Terms};
use crate::error::{ChimesError, Result};
pub use acd::Acd;
pub use chn::Chn;
pub use columns::{ModtranUnit, RadianceRun, SolarRun};
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// Options of a MODTRAN import.
#[derive(Debug, Clone, Default)]
pub struct ModtranOptions {
    /// Surface albedo of each radiance run, in file order (overrides SURREF found in the files).
    pub albedos: Option<Vec<f64>>,
    /// Solar zenith angle, degrees (needed unless a JSON output states it with IPARM = 12).
    pub solar_zenith_deg: Option<f64>,
    /// View zenith angle, degrees (0 = nadir; needed unless a JSON output states OBSZEN).
    pub view_zenith_deg: Option<f64>,
    /// Radiance unit override.
    pub unit: Option<ModtranUnit>,
}

/// Parsed MODTRAN files, before assembly.
#[derive(Debug, Clone, Default)]
pub struct ModtranFiles {
    pub runs: Vec<RadianceRun>,
    pub solar: Vec<SolarRun>,
    pub acd: Option<Acd>,
    pub chn: Option<Chn>,
    pub files: Vec<PathBuf>,
}

impl ModtranFiles {
    /// Read files, recognising the format by extension (`.json`, `.csv`, `.acd`, `.chn`; anything else is a
    /// tape7/.tp7/.7sc).
    pub fn read(paths: &[PathBuf], unit: Option<ModtranUnit>) -> Result<Self> {
        let mut f = Self::default();
        for p in paths {
            let ext = p
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase())
                .unwrap_or_default();
            match ext.as_str() {
                "json" => {
                    let j = json::read(p, unit)?;
                    f.runs.extend(j.radiance);
                    f.solar.extend(j.solar);
                }
                "csv" => f.runs.push(csv::read(p, unit)?),
                "acd" => f.acd = Some(acd::read(p)?),
                "chn" => f.chn = Some(chn::read(p)?),
                _ => match tape7::read(p, unit)? {
                    tape7::Tape7::Radiance(r) => f.runs.push(r),
                    tape7::Tape7::Solar(s) => f.solar.push(s),
                },
            }
            f.files.push(p.clone());
        }
        Ok(f)
    }
}

/// Values of `(src_nm, v)` on `dst_nm`: identical grids are copied, others interpolated linearly;
/// points outside the source range are an error.
pub fn onto(src_nm: &[f64], v: &[f64], dst_nm: &[f64], what: &str) -> Result<Vec<f64>> {
    if src_nm.len() == dst_nm.len()
        && src_nm
            .iter()
            .zip(dst_nm)
            .all(|(a, b)| (a - b).abs() <= 1e-6 * b.abs().max(1.0))
    {
        return Ok(v.to_vec());
    }
    let (lo, hi) = (src_nm[0], src_nm[src_nm.len() - 1]);
    dst_nm
        .iter()
        .map(|&x| {
            if x < lo - 1e-6 || x > hi + 1e-6 {
                return Err(ChimesError::invalid(
                    what,
                    format!("{x} nm is outside its grid {lo}–{hi} nm"),
                ));
            }
            let j = src_nm
                .partition_point(|&s| s < x)
                .clamp(1, src_nm.len().max(2) - 1);
            if src_nm.len() == 1 {
                return Ok(v[0]);
            }
            let (x0, x1) = (src_nm[j - 1], src_nm[j]);
            let t = ((x - x0) / (x1 - x0)).clamp(0.0, 1.0);
            Ok(v[j - 1] * (1.0 - t) + v[j] * t)
        })
        .collect()
}

fn need<T>(v: Option<T>, what: &str, hint: &str) -> Result<T> {
    v.ok_or_else(|| {
        ChimesError::invalid(
            what,
            format!("not available from the given MODTRAN files: {hint}"),
        )
    })
}

/// Assemble the chimes terms from parsed files (the recipe of the module documentation).
pub fn assemble(
    mut f: ModtranFiles,
    opts: &ModtranOptions,
    prov: &mut Provenance,
) -> Result<Terms> {
    let sza = opts
        .solar_zenith_deg
        .or_else(|| f.runs.iter().find_map(|r| r.solar_zenith_deg));
    let vza = opts
        .view_zenith_deg
        .or_else(|| f.runs.iter().find_map(|r| r.view_zenith_deg));
    let mu_s = need(sza, "solar zenith", "give --solar-zenith-deg")?
        .to_radians()
        .cos();
    let mu_v = need(vza, "view zenith", "give --view-zenith-deg")?
        .to_radians()
        .cos();
    if f.runs.is_empty() {
        let c = need(
            f.chn.take(),
            "radiance runs",
            "give three tape7/JSON/CSV radiance runs (albedo 0, 0.5, 1) or a MODTRAN 6 .chn",
        )?;
        return assemble_chn(c, f.acd.as_ref(), mu_s, mu_v, prov);
    }
    if let Some(a) = &opts.albedos {
        if a.len() != f.runs.len() {
            return Err(ChimesError::invalid(
                "albedos",
                format!("{} albedos for {} radiance runs", a.len(), f.runs.len()),
            ));
        }
        for (r, &v) in f.runs.iter_mut().zip(a) {
            r.albedo = Some(v);
        }
    }
    for r in &f.runs {
        if r.albedo.is_none() {
            return Err(ChimesError::invalid(
                "albedo",
                format!(
                    "{}: the run's surface albedo is not stated (SURREF); give --albedos",
                    r.source.display()
                ),
            ));
        }
    }
    f.runs
        .sort_by(|a, b| a.albedo.unwrap_or(0.0).total_cmp(&b.albedo.unwrap_or(0.0)));
    let grid = f.runs[0].wavelength_nm.clone();
    for r in &f.runs[1..] {
        if onto(&r.wavelength_nm, &r.total_radiance, &grid, "run grid").is_err()
            || r.wavelength_nm.len() != grid.len()
        {
            return Err(ChimesError::invalid(
                "radiance runs",
                format!("{} is on a different spectral grid", r.source.display()),
            ));
        }
    }
    let acd_on = |v: &Vec<f64>, what: &str| -> Option<Result<Vec<f64>>> {
        f.acd
            .as_ref()
            .map(|a| onto(&a.wavelength_nm, v, &grid, what))
    };
    let rho = |i: usize| f.runs[i].albedo.unwrap_or(0.0);
    let n_runs = f.runs.len();
    let terms = if n_runs >= 3 {
        let m = n_runs / 2;
        prov.notes.push(format!(
            "three-albedo recipe at albedos {}, {}, {}",
            rho(0),
            rho(m),
            rho(n_runs - 1)
        ));
        solve_three_albedos([
            (rho(0), &f.runs[0].total_radiance),
            (rho(m), &f.runs[m].total_radiance),
            (rho(n_runs - 1), &f.runs[n_runs - 1].total_radiance),
        ])?
    } else if n_runs == 2 {
        let a = need(
            f.acd.as_ref(),
            "spherical albedo",
            "two runs need the .acd (or give a third run)",
        )?;
        let s = onto(
            &a.wavelength_nm,
            &a.spherical_albedo,
            &grid,
            ".acd spherical albedo",
        )?;
        prov.notes
            .push("two-albedo recipe with the .acd spherical albedo".into());
        solve_two_albedos(
            [
                (rho(0), &f.runs[0].total_radiance),
                (rho(1), &f.runs[1].total_radiance),
            ],
            &s,
        )?
    } else {
        return Err(ChimesError::invalid(
            "radiance runs",
            "one run is not enough: give three albedos (0, 0.5, 1), or two and the .acd",
        ));
    };
    let n = grid.len();
    let t_dir_up = match f.acd.as_ref().and_then(|a| a.t_dir_obs.as_ref()) {
        Some(v) => onto(
            &f.acd
                .as_ref()
                .map_or(grid.clone(), |a| a.wavelength_nm.clone()),
            v,
            &grid,
            ".acd direct ground→sensor",
        )?,
        None => need(
            f.runs.iter().find_map(|r| r.los_transmittance.clone()),
            "direct ground→sensor transmittance",
            "needs TOT_TRANS or the .acd",
        )?,
    };
    let e0 = match f.runs.iter().find_map(|r| r.toa_sun_w_m2_um.clone()) {
        Some(v) => v,
        None => {
            let s = need(
                f.solar.first(),
                "TOA solar irradiance",
                "needs the TOA_SUN column or an IEMSCT = 3 run",
            )?;
            onto(&s.wavelength_nm, &s.toa_w_m2_um, &grid, "IEMSCT = 3 SOLAR")?
        }
    };
    let top = &f.runs[n_runs - 1];
    let eg0: Vec<f64> = match (&top.direct_ground_radiance, top.albedo) {
        (Some(d), Some(r)) if r > 0.0 => (0..n)
            .map(|i| PI * d[i] * (1.0 - terms.spherical_albedo[i] * r) / (r * t_dir_up[i]))
            .collect(),
        _ => {
            let a = need(
                f.acd.as_ref(),
                "ground irradiance",
                "needs DRCT_RFLT or the .acd diffuse ground→sensor transmittance",
            )?;
            let tdif = onto(
                &a.wavelength_nm,
                &a.t_dif_obs,
                &grid,
                ".acd diffuse ground→sensor",
            )?;
            (0..n)
                .map(|i| PI * terms.ground_term[i] / (t_dir_up[i] + tdif[i]))
                .collect()
        }
    };
    let t_dif_up: Vec<f64> = (0..n)
        .map(|i| PI * terms.ground_term[i] / eg0[i] - t_dir_up[i])
        .collect();
    let t_down: Vec<f64> = (0..n).map(|i| eg0[i] / (mu_s * e0[i])).collect();
    let t_dir_down: Vec<f64> = if let Some(v) = f.acd.as_ref().and_then(|a| a.t_dir_sun.as_ref()) {
        acd_on(v, ".acd direct sun→ground").unwrap_or_else(|| Ok(v.clone()))?
    } else if let Some(s) = f.solar.first() {
        let tr: Vec<f64> = s
            .transmitted_w_m2_um
            .iter()
            .zip(&s.toa_w_m2_um)
            .map(|(a, b)| if *b > 0.0 { a / b } else { 0.0 })
            .collect();
        onto(&s.wavelength_nm, &tr, &grid, "IEMSCT = 3 SOL_TR/SOLAR")?
    } else if let Some(a) = &f.acd {
        let d = onto(
            &a.wavelength_nm,
            &a.t_dif_sun,
            &grid,
            ".acd diffuse sun→ground",
        )?;
        (0..n).map(|i| t_down[i] - d[i]).collect()
    } else {
        return Err(ChimesError::invalid(
            "direct/diffuse irradiance split",
            "needs the .acd or an IEMSCT = 3 run with the observer on the ground",
        ));
    };
    Ok(Terms {
        mu_sun: mu_s,
        mu_view: mu_v,
        e_toa_w_m2_um: e0,
        path_radiance_w_m2_sr_um: terms.path_radiance,
        t_dif_down: (0..n).map(|i| t_down[i] - t_dir_down[i]).collect(),
        t_dir_down,
        t_dir_up,
        t_dif_up,
        spherical_albedo: terms.spherical_albedo,
        wavelength_nm: grid,
        ..Terms::default()
    })
}

fn assemble_chn(
    c: Chn,
    acd: Option<&Acd>,
    mu_s: f64,
    mu_v: f64,
    prov: &mut Provenance,
) -> Result<Terms> {
    let n = c.wavelength_nm.len();
    prov.notes.push("MODTRAN 6 .chn recipe: A, B, spherical albedo and sensor-path transmittance per channel (albedo-0 run)".into());
    let e0: Vec<f64> = c
        .mu_e0_over_pi_w_m2_sr_um
        .iter()
        .map(|v| PI * v / mu_s)
        .collect();
    let t_down: Vec<f64> = (0..n)
        .map(|i| c.a_direct[i] / c.sensor_path_transmittance[i])
        .collect();
    let t_dif_up: Vec<f64> = (0..n).map(|i| c.b_diffuse[i] / t_down[i]).collect();
    let t_dif_down: Vec<f64> = match acd {
        Some(a) => onto(
            &a.wavelength_nm,
            &a.t_dif_sun,
            &c.wavelength_nm,
            ".acd diffuse sun→ground",
        )?,
        None => {
            prov.unavailable.push("t_dif_down".into());
            prov.notes.push("no .acd: the sun→ground direct/diffuse split is unknown, all of Eg(0) is put in the direct term".into());
            vec![0.0; n]
        }
    };
    Ok(Terms {
        mu_sun: mu_s,
        mu_view: mu_v,
        e_toa_w_m2_um: e0,
        path_radiance_w_m2_sr_um: c.path_radiance_w_m2_sr_um,
        t_dir_down: (0..n).map(|i| t_down[i] - t_dif_down[i]).collect(),
        t_dif_down,
        t_dir_up: c.sensor_path_transmittance,
        t_dif_up,
        spherical_albedo: c.spherical_albedo,
        wavelength_nm: c.wavelength_nm,
        ..Terms::default()
    })
}

/// Import MODTRAN files as one fixed spectrum.
pub fn import(paths: &[PathBuf], opts: &ModtranOptions) -> Result<ImportedSource> {
    let files = ModtranFiles::read(paths, opts.unit)?;
    let mut prov = Provenance {
        program: "MODTRAN".into(),
        files: files
            .files
            .iter()
            .map(|p| p.display().to_string())
            .collect(),
        ..Provenance::default()
    };
    let spectrum = assemble(files, opts, &mut prov)?.into_spectrum(&mut prov)?;
    Ok(ImportedSource {
        name: format!(
            "modtran:{}",
            paths
                .first()
                .map_or(String::new(), |p: &PathBuf| p.display().to_string())
        ),
        spectrum,
        provenance: prov,
        sky: None,
    })
}

/// Convenience for one path.
pub fn import_one(path: &Path, opts: &ModtranOptions) -> Result<ImportedSource> {
    import(&[path.to_path_buf()], opts)
}
