//! MODTRAN 6 JSON: reading the JSON *output* (`{"MODTRAN": [{"MODTRANINPUT": …, "MODTRANOUTPUT":
//! {"SPECTRA": {"RADIANCE": {"FREQ": […], "TOTAL_RAD": […], …}}}}, …]}`, one entry per case) and writing
//! the JSON *input* of the three-albedo recipe for a chimes scenario.
use super::super::Terms;
use super::super::spectral::SpectralAxis;
use super::super::text::{Loc, read_text};
use super::columns::{
    AXIS, ModtranUnit, NamedColumns, RadianceRun, SOL_TR, SolarRun, TOTAL_RAD, normalise,
};
use crate::atmosphere::config::{AerosolModel, AtmosphereConfig};
use crate::atmosphere::profiles::ProfileKind;
use crate::error::{ChimesError, Result};
use serde_json::{Value, json};
use std::path::Path;

/// The cases of one JSON output file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JsonOutput {
    pub radiance: Vec<RadianceRun>,
    pub solar: Vec<SolarRun>,
}

fn num(v: &Value) -> Option<f64> {
    v.as_f64()
        .or_else(|| v.as_str().and_then(|s| s.trim().parse().ok()))
}

/// Parse a MODTRAN 6 JSON output; `unit` overrides the unit implied by SPECTRAL.XFLAG.
pub fn parse(path: &Path, text: &str, unit: Option<ModtranUnit>) -> Result<JsonOutput> {
    let root: Value = serde_json::from_str(text).map_err(|e| {
        ChimesError::format(
            path,
            format!("line {}, column {}", e.line(), e.column()),
            format!("invalid JSON: {e}"),
        )
    })?;
    let loc = Loc::new(path, 0);
    let cases = root
        .get("MODTRAN")
        .and_then(Value::as_array)
        .ok_or_else(|| loc.err("MODTRAN", "expected a top-level \"MODTRAN\" array of cases"))?;
    let mut out = JsonOutput::default();
    for (ci, case) in cases.iter().enumerate() {
        let at = |k: &str| format!("MODTRAN[{ci}].{k}");
        let input = case.get("MODTRANINPUT");
        let xflag = input
            .and_then(|i| i.pointer("/SPECTRAL/XFLAG"))
            .and_then(Value::as_str)
            .map(|s| s.trim().to_ascii_uppercase());
        let spectra = case
            .pointer("/MODTRANOUTPUT/SPECTRA")
            .and_then(Value::as_object)
            .ok_or_else(|| {
                loc.err(
                    &at("MODTRANOUTPUT.SPECTRA"),
                    "missing (run MODTRAN with JSONOPT including WRT_OUTPUT)",
                )
            })?;
        for (block_name, block) in spectra {
            let Some(obj) = block.as_object() else {
                continue;
            };
            let mut columns = Vec::new();
            let mut axis = None;
            for (k, v) in obj {
                let Some(arr) = v.as_array() else { continue };
                let vals: Option<Vec<f64>> = arr.iter().map(num).collect();
                let vals = vals.ok_or_else(|| {
                    loc.err(
                        &at(&format!("MODTRANOUTPUT.SPECTRA.{block_name}.{k}")),
                        "array holds a non-number",
                    )
                })?;
                let n = normalise(k);
                if AXIS.contains(&n.as_str()) {
                    axis = Some(
                        if n.starts_with("FREQ")
                            || n.starts_with("WAVNUM")
                            || n.starts_with("WAVENUMBER")
                        {
                            SpectralAxis::WavenumberCm1
                        } else if xflag.as_deref() == Some("M") || n.ends_with("MCRN") {
                            SpectralAxis::Micrometre
                        } else {
                            SpectralAxis::Nanometre
                        },
                    );
                    columns.insert(0, ("FREQ".to_string(), vals));
                } else {
                    columns.push((n, vals));
                }
            }
            let has = |cols: &[(String, Vec<f64>)], al: &[&str]| {
                cols.iter().any(|(n, _)| al.contains(&n.as_str()))
            };
            let is_radiance = has(&columns, TOTAL_RAD);
            if !is_radiance && !has(&columns, SOL_TR) {
                continue;
            }
            let axis = axis.ok_or_else(|| {
                loc.err(
                    &at(&format!("MODTRANOUTPUT.SPECTRA.{block_name}")),
                    "no FREQ/WAVLEN array",
                )
            })?;
            let len = columns[0].1.len();
            if let Some((n, _)) = columns.iter().find(|(_, v)| v.len() != len) {
                return Err(loc.err(
                    &at(&format!("MODTRANOUTPUT.SPECTRA.{block_name}.{n}")),
                    format!("length differs from the spectral axis ({len})"),
                ));
            }
            let unit = unit.unwrap_or(match xflag.as_deref() {
                Some("N") => ModtranUnit::MicrowattPerCm2,
                _ => ModtranUnit::WattPerCm2,
            });
            let nc = NamedColumns {
                path,
                columns,
                axis,
                unit,
            };
            if is_radiance {
                let mut run = nc.radiance_run()?;
                let surf_const = input
                    .and_then(|i| i.pointer("/SURFACE/SURFTYPE"))
                    .and_then(Value::as_str)
                    .is_none_or(|s| s.contains("CONSTANT"));
                run.albedo = input
                    .and_then(|i| i.pointer("/SURFACE/SURREF"))
                    .and_then(num)
                    .filter(|_| surf_const);
                let geom = input.and_then(|i| i.get("GEOMETRY"));
                if geom.and_then(|g| g.get("IPARM")).and_then(num) == Some(12.0) {
                    run.solar_zenith_deg = geom.and_then(|g| g.get("PARM2")).and_then(num);
                    run.relative_azimuth_deg = geom.and_then(|g| g.get("PARM1")).and_then(num);
                }
                let obszen = geom.and_then(|g| g.get("OBSZEN")).and_then(num);
                run.looking_up = obszen.is_some_and(|z| z < 90.0);
                run.view_zenith_deg = obszen.map(|z| if z > 90.0 { 180.0 - z } else { z });
                out.radiance.push(run);
            } else {
                out.solar.push(nc.solar_run()?);
            }
        }
    }
    if out.radiance.is_empty() && out.solar.is_empty() {
        return Err(loc.err(
            "MODTRAN[].MODTRANOUTPUT.SPECTRA",
            "no spectrum with TOTAL_RAD or SOL_TR found",
        ));
    }
    Ok(out)
}

/// Read a MODTRAN 6 JSON output file.
pub fn read(path: &Path, unit: Option<ModtranUnit>) -> Result<JsonOutput> {
    parse(path, &read_text(path)?, unit)
}

/// Write `t` as a MODTRAN 6 JSON output with one case per albedo (wavenumber axis, W cm⁻² sr⁻¹ / cm⁻¹).
pub fn write_output(t: &Terms, albedos: &[f64]) -> String {
    let n = t.wavelength_nm.len();
    let idx: Vec<usize> = (0..n).rev().collect();
    let f = |i: usize| {
        1.0 / ModtranUnit::WattPerCm2.factor(SpectralAxis::WavenumberCm1, t.wavelength_nm[i])
    };
    let cases: Vec<Value> = albedos
        .iter()
        .map(|&rho| {
            let m = |i: usize| rho / (1.0 - t.spherical_albedo[i] * rho);
            let col = |g: &dyn Fn(usize) -> f64| -> Vec<f64> { idx.iter().map(|&i| g(i)).collect() };
            json!({
                "MODTRANINPUT": {
                    "SURFACE": {"SURFTYPE": "REFL_CONSTANT", "SURREF": rho},
                    "GEOMETRY": {"IPARM": 12, "PARM2": t.mu_sun.acos().to_degrees(), "OBSZEN": 180.0 - t.mu_view.acos().to_degrees()},
                    "SPECTRAL": {"XFLAG": "W"}
                },
                "MODTRANOUTPUT": {"SPECTRA": {"RADIANCE": {
                    "FREQ": col(&|i| 1.0e7 / t.wavelength_nm[i]),
                    "TOT_TRANS": col(&|i| t.t_dir_up_total(i)),
                    "SOL_SCAT": col(&|i| t.path_radiance_w_m2_sr_um[i] * f(i)),
                    "GRND_RFLT": col(&|i| t.ground_term(i) * m(i) * f(i)),
                    "DRCT_RFLT": col(&|i| t.ground_term_direct(i) * m(i) * f(i)),
                    "TOTAL_RAD": col(&|i| (t.path_radiance_w_m2_sr_um[i] + t.ground_term(i) * m(i)) * f(i)),
                    "TOA_SUN": col(&|i| t.e_toa_w_m2_um[i] * f(i)),
                }}}
            })
        })
        .collect();
    serde_json::to_string_pretty(&json!({ "MODTRAN": cases })).unwrap_or_default()
}

fn model_name(p: ProfileKind) -> &'static str {
    match p {
        ProfileKind::Tropical => "ATM_TROPICAL",
        ProfileKind::MidlatitudeSummer => "ATM_MIDLAT_SUMMER",
        ProfileKind::MidlatitudeWinter => "ATM_MIDLAT_WINTER",
        ProfileKind::SubarcticSummer => "ATM_SUBARC_SUMMER",
        ProfileKind::SubarcticWinter => "ATM_SUBARC_WINTER",
        ProfileKind::UsStandard1976 => "ATM_US_STANDARD_1976",
    }
}

/// MODTRAN 6 JSON input for a chimes scenario: three cases at SURREF 0, 0.5 and 1 (REFL_CONSTANT — SURREF
/// has no effect with other surface types), DISORT with DISALB so the `.acd` is written, JSON + CSV output,
/// nm grid of the scenario. The user runs `mod6c_cons <name>.json` and imports the results with
/// `chimes lut build --backend modtran` or [`super::import`].
pub fn write_input(cfg: &AtmosphereConfig, name: &str) -> Result<String> {
    let (sza, saa) = cfg.solar_angles_deg()?;
    let g = &cfg.geometry;
    let grid = cfg.spectral.grid_nm();
    let (v1, v2) = (
        grid.first().copied().unwrap_or(cfg.spectral.start_nm),
        grid.last().copied().unwrap_or(cfg.spectral.end_nm),
    );
    let ihaze = match cfg.aerosol.model {
        AerosolModel::None => "AER_NONE",
        AerosolModel::Continental | AerosolModel::Parametric => "AER_RURAL",
        AerosolModel::Maritime => "AER_MARITIME_NAVY",
        AerosolModel::Urban => "AER_URBAN",
    };
    let mut aerosols = json!({"IHAZE": ihaze, "VIS": -cfg.aerosol.aot550, "ICLD": "CLOUD_NONE"});
    if let Some(c) = &cfg.cloud {
        let tau = c.optical_depth_geometric();
        aerosols["ICLD"] = json!("CLOUD_STRATUS");
        aerosols["CALT"] = json!(c.base_km);
        aerosols["CTHIK"] = json!(c.thickness_km);
        aerosols["CEXT"] = json!(if c.thickness_km > 0.0 {
            tau / c.thickness_km
        } else {
            0.0
        });
    }
    let cases: Vec<Value> = [0.0, 0.5, 1.0]
        .iter()
        .enumerate()
        .map(|(i, rho)| {
            let case_name = format!("{name}_alb{rho:.1}");
            json!({"MODTRANINPUT": {
                "NAME": case_name,
                "CASE": i,
                "DESCRIPTION": "chimes three-albedo recipe (docs/rt-sources.md)",
                "RTOPTIONS": {"MODTRN": "RT_CORRK_FAST", "LYMOLC": false, "T_BEST": false,
                               "IEMSCT": "RT_SOLAR_AND_THERMAL", "IMULT": "RT_DISORT", "DISALB": true,
                               "NSTR": cfg.solver.streams.max(8), "SOLCON": 0.0},
                "ATMOSPHERE": {"MODEL": model_name(cfg.atmosphere.profile), "CO2MX": cfg.atmosphere.co2_ppm,
                               "H2OSTR": cfg.water_vapour_g_cm2(), "H2OUNIT": "g",
                               "O3STR": cfg.ozone_cm_atm(), "O3UNIT": "a"},
                "AEROSOLS": aerosols,
                "GEOMETRY": {"ITYPE": 2, "IPARM": 12, "IDAY": cfg.day_of_year().ok().flatten().unwrap_or(172),
                             "PARM1": (g.view_azimuth_deg - saa).rem_euclid(360.0), "PARM2": sza,
                             "H1ALT": g.sensor_altitude_km, "H2ALT": g.ground_altitude_km,
                             "OBSZEN": 180.0 - g.view_zenith_deg},
                "SURFACE": {"SURFTYPE": "REFL_CONSTANT", "SURREF": rho, "GNDALT": g.ground_altitude_km},
                "SPECTRAL": {"V1": v1, "V2": v2, "DV": cfg.spectral.step_nm, "FWHM": cfg.spectral.step_nm,
                             "XFLAG": "N", "YFLAG": "R", "FLAGS": "NT A   "},
                "FILEOPTIONS": {"JSONOPT": "WRT_ALL", "JSONPRNT": format!("{case_name}_out.json"),
                                "CSVPRNT": format!("{case_name}.csv"), "NOPRNT": 2}
            }})
        })
        .collect();
    serde_json::to_string_pretty(&json!({ "MODTRAN": cases }))
        .map_err(|e| ChimesError::invalid("MODTRAN JSON", e.to_string()))
}
