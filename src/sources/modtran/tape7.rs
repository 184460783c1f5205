//! Legacy MODTRAN `tape7` / `.tp7` and its scanned (convolved) form `.7sc`.
//!
//! Layout: the card deck (tape5) is echoed first; card 1 carries IEMSCT in columns 11–15 and SURREF in
//! columns 74–80. Then one header line names the columns, optionally followed by a units line, then data
//! rows until a `-9999.` line. The column set depends on IEMSCT: 0 = transmittances only, 1 = thermal
//! radiance, 2 = solar + thermal radiance (`FREQ TOT_TRANS PTH_THRML … TOTAL_RAD … TOA_SUN …`),
//! 3 = transmitted solar irradiance (`FREQ TRANS SOL TR SOLAR DEPTH`). chimes reads the columns by name
//! from the header, so reordered or missing optional columns are handled.
use super::super::Terms;
use super::super::spectral::SpectralAxis;
use super::super::text::{Loc, parse_num, read_text, tokens};
use super::columns::{ModtranUnit, NamedColumns, RadianceRun, SolarRun, axis_from_text, normalise};
use crate::error::Result;
use std::fmt::Write as _;
use std::path::Path;

/// What one tape7 holds.
#[derive(Debug, Clone, PartialEq)]
pub enum Tape7 {
    /// IEMSCT = 2.
    Radiance(RadianceRun),
    /// IEMSCT = 3.
    Solar(SolarRun),
}

/// Card 1 fields that matter: IEMSCT and SURREF (None when blank or non-numeric, e.g. `LAMBER`).
fn card1(line: &str) -> (Option<i64>, Option<f64>) {
    let field = |a: usize, b: usize| {
        line.get(a..b.min(line.len()))
            .map(str::trim)
            .filter(|s| !s.is_empty())
    };
    let iemsct = field(10, 15).and_then(|s| s.parse().ok());
    let surref = field(73, 80)
        .and_then(|s| s.parse::<f64>().ok())
        .filter(|v| (0.0..=1.0).contains(v));
    (iemsct, surref)
}

fn is_header(line: &str) -> bool {
    line.split_whitespace().next().is_some_and(|t| {
        let u = t.to_ascii_uppercase();
        u.starts_with("FREQ")
            || u.starts_with("WAVLEN")
            || u.starts_with("WAVELEN")
            || u.starts_with("WAVNUM")
    })
}

/// Header names with MODTRAN's two-word names joined (`SOL TR` → `SOL_TR`, `COMBIN TRANS` → `COMBIN_TRANS`).
fn header_names(line: &str) -> Vec<String> {
    let raw: Vec<&str> = line.split_whitespace().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < raw.len() {
        let a = raw[i].to_ascii_uppercase();
        let b = raw.get(i + 1).map(|s| s.to_ascii_uppercase());
        match (a.as_str(), b.as_deref()) {
            ("SOL", Some("TR")) | ("COMBIN", Some("TRANS")) => {
                out.push(normalise(&format!("{a}_{}", b.unwrap_or_default())));
                i += 2;
            }
            _ => {
                out.push(normalise(&a));
                i += 1;
            }
        }
    }
    out
}

/// Parse a tape7 / .7sc text. `unit` overrides the radiance unit detected from the units line.
pub fn parse(path: &Path, text: &str, unit: Option<ModtranUnit>) -> Result<Tape7> {
    let lines: Vec<&str> = text.lines().collect();
    let (iemsct, surref) = lines.first().map_or((None, None), |l| card1(l));
    let h = lines.iter().position(|l| is_header(l)).ok_or_else(|| {
        Loc::new(path, 0).err(
            "header",
            "no column header line (starting with FREQ or WAVLEN) found",
        )
    })?;
    match iemsct {
        Some(0) => return Err(Loc::new(path, 1).err("IEMSCT", "IEMSCT = 0 is a transmittance-only run: chimes needs IEMSCT = 2 (solar + thermal radiance) runs, see docs/rt-sources.md")),
        Some(1) => return Err(Loc::new(path, 1).err("IEMSCT", "IEMSCT = 1 is a thermal-only radiance run: chimes needs IEMSCT = 2 (solar + thermal radiance)")),
        Some(k) if k != 2 && k != 3 => return Err(Loc::new(path, 1).err("IEMSCT", format!("unsupported IEMSCT {k}; expected 2 (radiance) or 3 (solar irradiance)"))),
        _ => {}
    }
    let names = header_names(lines[h]);
    // Optional units line: no token parses as a number.
    let mut start = h + 1;
    let mut units_text = String::new();
    if let Some(l) = lines.get(start) {
        let toks = tokens(l);
        if !toks.is_empty()
            && toks
                .iter()
                .all(|t| t.replace(['D', 'd'], "E").parse::<f64>().is_err())
        {
            units_text = l.to_string();
            start += 1;
        }
    }
    let axis = axis_from_text(&format!(
        "{} {}",
        lines[h].split_whitespace().next().unwrap_or(""),
        units_text.split_whitespace().next().unwrap_or("")
    ))
    .unwrap_or(SpectralAxis::WavenumberCm1);
    let unit = unit
        .or_else(|| ModtranUnit::detect(&units_text))
        .unwrap_or_else(|| ModtranUnit::default_for(axis));
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for (i, line) in lines.iter().enumerate().skip(start) {
        let toks = tokens(line);
        if toks.is_empty() {
            continue;
        }
        let loc = Loc::new(path, i + 1);
        if parse_num(toks[0], &loc, &names[0]).is_ok_and(|v| v <= -9999.0) {
            break;
        }
        if toks.len() != names.len() {
            return Err(loc.err(
                names
                    .get(toks.len())
                    .map_or(names[names.len() - 1].as_str(), |s| s),
                format!(
                    "expected {} columns ({}), found {}",
                    names.len(),
                    names.join(" "),
                    toks.len()
                ),
            ));
        }
        for ((tok, name), col) in toks.iter().zip(&names).zip(cols.iter_mut()) {
            col.push(parse_num(tok, &loc, name)?);
        }
    }
    if cols[0].is_empty() {
        return Err(Loc::new(path, h + 1).err(&names[0], "no data rows after the header"));
    }
    let nc = NamedColumns {
        path,
        columns: names.iter().cloned().zip(cols).collect(),
        axis,
        unit,
    };
    let has = |n: &str| names.iter().any(|x| x == n);
    let kind = iemsct.unwrap_or(if has("TOTAL_RAD") {
        2
    } else if has("SOL_TR") {
        3
    } else {
        -1
    });
    match kind {
        2 => {
            let mut run = nc.radiance_run()?;
            run.albedo = surref;
            Ok(Tape7::Radiance(run))
        }
        3 => Ok(Tape7::Solar(nc.solar_run()?)),
        _ => Err(Loc::new(path, h + 1).err("header", "cannot tell the run type: no IEMSCT on card 1 and neither TOTAL_RAD nor SOL TR among the columns")),
    }
}

/// Read a tape7 / .7sc file.
pub fn read(path: &Path, unit: Option<ModtranUnit>) -> Result<Tape7> {
    parse(path, &read_text(path)?, unit)
}

/// Fortran-style `E` field: `0.12345E-05`.
pub fn fortran_e(x: f64, digits: usize) -> String {
    if x == 0.0 {
        return format!("{:.*}E+00", digits, 0.0);
    }
    let e = x.abs().log10().floor() as i32 + 1;
    let mut m = x / 10f64.powi(e);
    let mut e = e;
    if (m.abs() * 10f64.powi(digits as i32)).round() >= 10f64.powi(digits as i32) {
        m /= 10.0;
        e += 1;
    }
    format!(
        "{m:.digits$}E{}{:02}",
        if e < 0 { '-' } else { '+' },
        e.abs()
    )
}

fn card1_line(iemsct: u8, albedo: f64) -> String {
    format!(
        "TM  2    2{iemsct:5}    1    2    2    2    2    2    2    1    1    0   0.000{albedo:7.2}   "
    )
}

/// Write `t` as a tape7 of an IEMSCT = 2 run over a homogeneous Lambertian ground of albedo `rho`
/// (wavenumber axis, W cm⁻² sr⁻¹ / cm⁻¹, or nm axis in µW cm⁻² sr⁻¹ nm⁻¹).
///
/// Columns the embedded model does not compute are written as zero, not estimated: the thermal ones
/// (no emission below 2.5 µm is modelled), `SING_SCAT` (the path radiance `SOL_SCAT` is not split into
/// orders of scattering), `REF_SOL`, `SOL@OBS`, `DIR_EM`, `BBODY_T[K]`. The reader takes columns by name
/// and needs none of them.
pub fn write_radiance(t: &Terms, rho: f64, axis: SpectralAxis) -> String {
    let unit = ModtranUnit::default_for(axis);
    let mut o = String::new();
    let _ = writeln!(o, "{}", card1_line(2, rho));
    let _ = writeln!(
        o,
        "    1    0    0    0    0    0    23.0     0.000     0.000     0.000     0.000"
    );
    let axis_name = if axis == SpectralAxis::WavenumberCm1 {
        "FREQ"
    } else {
        "WAVLEN"
    };
    let _ = writeln!(
        o,
        " {axis_name} TOT_TRANS  PTH_THRML  THRML_SCT  SURF_EMIS   SOL_SCAT  SING_SCAT  GRND_RFLT  DRCT_RFLT  TOTAL_RAD  REF_SOL  SOL@OBS   DEPTH DIR_EM    TOA_SUN BBODY_T[K]"
    );
    let units = match axis {
        SpectralAxis::WavenumberCm1 => " CM-1       W CM-2 SR-1 / CM-1",
        SpectralAxis::Nanometre => " NM         UW CM-2 SR-1 / NM",
        SpectralAxis::Micrometre => " MCRN       W CM-2 SR-1 / MICRN",
    };
    let _ = writeln!(o, "{units}");
    let mut idx: Vec<usize> = (0..t.wavelength_nm.len()).collect();
    if axis == SpectralAxis::WavenumberCm1 {
        idx.reverse();
    }
    for i in idx {
        let nm = t.wavelength_nm[i];
        let f = 1.0 / unit.factor(axis, nm);
        let a = t.ground_term(i);
        let ad = t.ground_term_direct(i);
        let m = rho / (1.0 - t.spherical_albedo[i] * rho);
        let lp = t.path_radiance_w_m2_sr_um[i];
        let total = lp + a * m;
        let x = axis.from_nm(nm);
        let e = |v: f64| fortran_e(v * f, 6);
        let _ = writeln!(
            o,
            "{x:10.4} {:>9.7} {} {} {} {} {} {} {} {} {} {} {:>7.4} {:>6.4} {} {:>9.2}",
            t.t_dir_up_total(i),
            e(0.0),
            e(0.0),
            e(0.0),
            e(lp),
            e(0.0),
            e(a * m),
            e(ad * m),
            e(total),
            e(0.0),
            e(0.0),
            -t.mu_view * t.t_dir_up_total(i).ln(),
            0.0,
            e(t.e_toa_w_m2_um[i]),
            0.0
        );
    }
    let _ = writeln!(o, " -9999.");
    o
}

/// Write the IEMSCT = 3 companion run (sun→ground transmitted solar irradiance, observer on the ground).
pub fn write_solar(t: &Terms, axis: SpectralAxis) -> String {
    let unit = ModtranUnit::default_for(axis);
    let mut o = String::new();
    let _ = writeln!(o, "{}", card1_line(3, 0.0));
    let axis_name = if axis == SpectralAxis::WavenumberCm1 {
        "FREQ"
    } else {
        "WAVLEN"
    };
    let _ = writeln!(o, " {axis_name}    TRANS     SOL TR      SOLAR   DEPTH");
    let mut idx: Vec<usize> = (0..t.wavelength_nm.len()).collect();
    if axis == SpectralAxis::WavenumberCm1 {
        idx.reverse();
    }
    for i in idx {
        let nm = t.wavelength_nm[i];
        let f = 1.0 / unit.factor(axis, nm);
        let tr = t.t_dir_down_total(i);
        let _ = writeln!(
            o,
            "{:10.4} {tr:9.6} {} {} {:7.4}",
            axis.from_nm(nm),
            fortran_e(t.e_toa_w_m2_um[i] * tr * f, 6),
            fortran_e(t.e_toa_w_m2_um[i] * f, 6),
            -t.mu_sun * tr.ln()
        );
    }
    let _ = writeln!(o, " -9999.");
    o
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn fortran_e_format() {
        assert_eq!(fortran_e(1.23456e-6, 4), "0.1235E-05");
        assert_eq!(fortran_e(-0.5, 3), "-0.500E+00");
        assert_eq!(fortran_e(9.99996, 4), "0.1000E+02");
        assert_eq!(
            parse_num(&fortran_e(3.3e-8, 5), &Loc::new(Path::new("x"), 1), "f").unwrap(),
            3.3e-8
        );
    }
}
