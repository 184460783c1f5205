//! Downwelling sky radiance from MODTRAN 6 JSON output: one case per line of sight, the observer on the
//! ground looking up (`GEOMETRY.OBSZEN` < 90°, the zenith angle of the line of sight), `IPARM` = 12 with
//! `PARM1` the azimuth between the line of sight and the sun (0 = looking towards the sun), `TOTAL_RAD`
//! the sky radiance (IEMSCT = 2). The cases must fill a zenith × relative-azimuth grid; relative azimuths
//! within [0, 180] are mirrored to the full circle. MODTRAN prints no diffuse irradiance with these runs:
//! the scene checks the dome's cosine integral against its atmosphere's instead.
use super::columns::ModtranUnit;
use super::json;
use crate::error::Result;
use crate::sources::SkyRadiance;
use crate::sources::spectral::SpectralAxis;
use crate::sources::text::Loc;
use serde_json::{Value, json};
use std::path::Path;

/// Distinct values (within 1e-6), sorted.
fn distinct(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut d: Vec<f64> = v.collect();
    d.sort_by(|a, b| a.total_cmp(b));
    d.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    d
}

/// The sky of the looking-up cases of a MODTRAN 6 JSON output (other cases are ignored).
pub fn parse_sky(
    path: &Path,
    text: &str,
    sun_azimuth_deg: f64,
    unit: Option<ModtranUnit>,
) -> Result<SkyRadiance> {
    let loc = Loc::new(path, 0);
    let runs: Vec<_> = json::parse(path, text, unit)?
        .radiance
        .into_iter()
        .filter(|r| r.looking_up)
        .collect();
    if runs.is_empty() {
        return Err(loc.err(
            "MODTRAN[].MODTRANINPUT.GEOMETRY.OBSZEN",
            "no case looks up (OBSZEN < 90°, observer on the ground): no sky radiance",
        ));
    }
    let mut cells = Vec::with_capacity(runs.len());
    for (i, r) in runs.iter().enumerate() {
        let rel = r.relative_azimuth_deg.ok_or_else(|| {
            loc.err(
                &format!("MODTRAN[{i}].MODTRANINPUT.GEOMETRY.PARM1"),
                "needs IPARM = 12 with PARM1 = azimuth between the line of sight and the sun",
            )
        })?;
        let r360 = rel.rem_euclid(360.0);
        let folded = if r360 > 180.0 { 360.0 - r360 } else { r360 };
        cells.push((r.view_zenith_deg.unwrap_or(0.0), folded));
        if r.wavelength_nm != runs[0].wavelength_nm {
            return Err(loc.err(
                &format!("MODTRAN[{i}].MODTRANOUTPUT.SPECTRA"),
                "the spectral grid differs from the first looking-up case's",
            ));
        }
    }
    let zen = distinct(cells.iter().map(|c| c.0));
    let rel = distinct(cells.iter().map(|c| c.1));
    let mut which = vec![None; zen.len() * rel.len()];
    for (i, c) in cells.iter().enumerate() {
        let iz = zen.iter().position(|z| (z - c.0).abs() < 1e-6).unwrap_or(0);
        let ir = rel.iter().position(|r| (r - c.1).abs() < 1e-6).unwrap_or(0);
        if which[iz * rel.len() + ir].replace(i).is_some() {
            return Err(loc.err(
                &format!("MODTRAN[{i}].MODTRANINPUT.GEOMETRY"),
                format!(
                    "line of sight (OBSZEN {}, |PARM1| {}) given twice",
                    c.0, c.1
                ),
            ));
        }
    }
    if let Some(k) = which.iter().position(|w| w.is_none()) {
        return Err(loc.err(
            "MODTRAN[].MODTRANINPUT.GEOMETRY",
            format!(
                "the cases must fill a zenith × azimuth grid: OBSZEN {} with |PARM1| {} is missing",
                zen[k / rel.len()],
                rel[k % rel.len()]
            ),
        ));
    }
    let which: Vec<usize> = which.into_iter().flatten().collect();
    crate::sources::sky::sky_from_relative_azimuths(
        runs[0].wavelength_nm.clone(),
        zen,
        &rel,
        sun_azimuth_deg,
        |w, iz, j| runs[which[iz * rel.len() + j]].total_radiance[w],
    )
    .map_err(|e| {
        loc.err(
            "TOTAL_RAD",
            format!("the sky read is not a valid dome: {e}"),
        )
    })
}

/// Read the sky of a MODTRAN 6 JSON output file.
pub fn read_sky(
    path: &Path,
    sun_azimuth_deg: f64,
    unit: Option<ModtranUnit>,
) -> Result<SkyRadiance> {
    parse_sky(
        path,
        &crate::sources::text::read_text(path)?,
        sun_azimuth_deg,
        unit,
    )
}

/// Write `sky` as MODTRAN 6 JSON output, one looking-up case per direction whose azimuth relative to the
/// sun lies within [0, 180] (nm axis, XFLAG N: µW cm⁻² sr⁻¹ nm⁻¹).
pub fn write_sky(sky: &SkyRadiance, sun_zenith_deg: f64, sun_azimuth_deg: f64) -> String {
    let unit = |nm: f64| ModtranUnit::MicrowattPerCm2.factor(SpectralAxis::Nanometre, nm);
    let mut cases = Vec::new();
    for (iz, z) in sky.zenith_deg.iter().enumerate() {
        for (ia, a) in sky.azimuth_deg.iter().enumerate() {
            let rel = (a - sun_azimuth_deg).rem_euclid(360.0);
            if rel > 180.0 + 1e-9 {
                continue;
            }
            let rad: Vec<f64> = sky
                .wavelength_nm
                .iter()
                .enumerate()
                .map(|(w, nm)| sky.radiance_w_m2_sr_um[sky.index(w, iz, ia)] / unit(*nm))
                .collect();
            cases.push(json!({
                "MODTRANINPUT": {
                    "NAME": format!("sky_z{z}_a{rel}"),
                    "RTOPTIONS": {"IEMSCT": "RT_SOLAR_AND_THERMAL"},
                    "GEOMETRY": {"ITYPE": 2, "IPARM": 12, "PARM1": rel, "PARM2": sun_zenith_deg,
                                 "H1ALT": 0.0, "OBSZEN": z},
                    "SPECTRAL": {"XFLAG": "N"},
                    "SURFACE": {"SURFTYPE": "REFL_CONSTANT", "SURREF": 0.0}
                },
                "MODTRANOUTPUT": {"SPECTRA": {"RADIANCE": {
                    "WAVLEN": sky.wavelength_nm, "TOTAL_RAD": rad
                }}}
            }));
        }
    }
    serde_json::to_string_pretty(&Value::Object(
        [("MODTRAN".to_string(), Value::Array(cases))]
            .into_iter()
            .collect(),
    ))
    .unwrap_or_default()
}
