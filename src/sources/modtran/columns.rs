//! MODTRAN spectral-output columns shared by tape7/.7sc, the MODTRAN6 CSV and the MODTRAN6 JSON output:
//! name normalisation, aliases, and conversion of one table into a [`RadianceRun`] in chimes units.
use super::super::spectral::{SpectralAxis, increasing_order, per_cm2_density_to_w_m2_um, permute};
use super::super::text::Loc;
use crate::error::Result;
use std::path::{Path, PathBuf};

/// Radiance / irradiance unit of MODTRAN's spectral output.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ModtranUnit {
    /// W cm⁻² [sr⁻¹] per spectral-axis unit (cm⁻¹, nm or µm): MODTRAN's default.
    WattPerCm2,
    /// µW cm⁻² [sr⁻¹] per axis unit (MODTRAN's nm output, XFLAG = N).
    MicrowattPerCm2,
}

impl ModtranUnit {
    /// Factor to W m⁻² [sr⁻¹] µm⁻¹ at `nm`.
    pub fn factor(self, axis: SpectralAxis, nm: f64) -> f64 {
        let base = per_cm2_density_to_w_m2_um(axis, nm);
        match self {
            Self::WattPerCm2 => base,
            Self::MicrowattPerCm2 => base * 1e-6,
        }
    }
    /// The unit MODTRAN uses with a spectral axis flag (XFLAG W/M/N).
    pub fn default_for(axis: SpectralAxis) -> Self {
        match axis {
            SpectralAxis::Nanometre => Self::MicrowattPerCm2,
            _ => Self::WattPerCm2,
        }
    }
    /// Detect from a units text (`W CM-2 SR-1 / CM-1`, `UW CM-2 SR-1 / NM`, …).
    pub fn detect(text: &str) -> Option<Self> {
        let t = text.to_ascii_uppercase();
        if t.contains("UW") || t.contains("MICROW") || t.contains("µW") {
            Some(Self::MicrowattPerCm2)
        } else if t.contains("W CM-2") || t.contains("W SR-1 CM-2") || t.contains("W/CM2") {
            Some(Self::WattPerCm2)
        } else {
            None
        }
    }
}

/// Canonical column name: upper case, `@` → `_AT_`, units in parentheses or brackets dropped, blanks → `_`.
pub fn normalise(name: &str) -> String {
    let mut s = String::new();
    let mut depth = 0;
    for c in name.chars() {
        match c {
            '(' | '[' => depth += 1,
            ')' | ']' => depth -= 1,
            _ if depth > 0 => {}
            '@' => s.push_str("_AT_"),
            c if c.is_whitespace() || c == '-' && s.is_empty() => s.push('_'),
            c => s.push(c.to_ascii_uppercase()),
        }
    }
    let s = s.trim_matches('_').to_string();
    let mut out = String::new();
    for c in s.chars() {
        if !(c == '_' && out.ends_with('_')) {
            out.push(c);
        }
    }
    out
}

/// Aliases of the columns chimes uses (normalised names).
pub const AXIS: &[&str] = &[
    "FREQ",
    "FREQUENCY",
    "WAVENUMBER",
    "WAVNUM",
    "WAVLEN",
    "WAVELEN",
    "WAVELENGTH",
    "WAVLEN_NM",
    "WAVLEN_MCRN",
];
pub const TOTAL_RAD: &[&str] = &["TOTAL_RAD", "TOA_RAD", "TOT_RAD", "TOTAL_RADIANCE"];
pub const DRCT_RFLT: &[&str] = &["DRCT_RFLT", "DIRECT_RFLT", "DRCT_REFL"];
pub const GRND_RFLT: &[&str] = &["GRND_RFLT", "GROUND_RFLT"];
pub const TOT_TRANS: &[&str] = &["TOT_TRANS", "TOTAL_TRANS", "COMBIN_TRANS", "TRANS"];
pub const TOA_SUN: &[&str] = &["TOA_SUN", "TOA_SOLAR"];
pub const SOL_TR: &[&str] = &["SOL_TR", "TRANS_SOL", "SOL_TRANS"];
pub const SOLAR: &[&str] = &["SOLAR", "SOLAR_IRR"];

/// Spectral axis from the axis column's raw name/units text (`FREQ`, `CM-1` → wavenumber; `NM`; `MICRN`/`UM`).
pub fn axis_from_text(text: &str) -> Option<SpectralAxis> {
    let t = text.to_ascii_uppercase();
    if t.contains("CM-1") || t.contains("FREQ") || t.contains("WAVNUM") || t.contains("WAVENUMBER")
    {
        Some(SpectralAxis::WavenumberCm1)
    } else if t.contains("NM") || t.contains("NANOM") {
        Some(SpectralAxis::Nanometre)
    } else if t.contains("MICR") || t.contains("MCRN") || t.contains("UM") || t.contains("µM") {
        Some(SpectralAxis::Micrometre)
    } else if t.contains("WAVLEN") || t.contains("WAVELEN") {
        // MODTRAN labels a wavelength axis WAVLEN; without a unit it is in nm.
        Some(SpectralAxis::Nanometre)
    } else {
        None
    }
}

/// One MODTRAN radiance run (IEMSCT = 2) in chimes units on an increasing wavelength grid.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RadianceRun {
    pub source: PathBuf,
    /// Surface albedo of the run (SURREF), when the file states it.
    pub albedo: Option<f64>,
    pub solar_zenith_deg: Option<f64>,
    pub view_zenith_deg: Option<f64>,
    /// The line of sight points up (JSON `OBSZEN` < 90°: an observer on the ground seeing the sky).
    pub looking_up: bool,
    /// JSON `PARM1` with `IPARM` = 12: azimuth between the line of sight and the sun, degrees.
    pub relative_azimuth_deg: Option<f64>,
    pub wavelength_nm: Vec<f64>,
    /// TOTAL_RAD, W m⁻² sr⁻¹ µm⁻¹.
    pub total_radiance: Vec<f64>,
    /// DRCT_RFLT: ground-reflected radiance transmitted directly to the sensor.
    pub direct_ground_radiance: Option<Vec<f64>>,
    /// TOT_TRANS: line-of-sight (direct) transmittance ground→sensor, gas included.
    pub los_transmittance: Option<Vec<f64>>,
    /// TOA_SUN: top-of-atmosphere solar irradiance normal to the beam, W m⁻² µm⁻¹.
    pub toa_sun_w_m2_um: Option<Vec<f64>>,
}

/// A transmitted-solar-irradiance run (IEMSCT = 3) with the observer on the ground.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SolarRun {
    pub source: PathBuf,
    pub wavelength_nm: Vec<f64>,
    /// Sun→ground transmitted (direct) solar irradiance normal to the beam, W m⁻² µm⁻¹.
    pub transmitted_w_m2_um: Vec<f64>,
    /// TOA solar irradiance normal to the beam, W m⁻² µm⁻¹.
    pub toa_w_m2_um: Vec<f64>,
}

/// Named columns of one spectral table (already parsed numbers, in file order).
pub struct NamedColumns<'a> {
    pub path: &'a Path,
    /// (normalised name, values).
    pub columns: Vec<(String, Vec<f64>)>,
    pub axis: SpectralAxis,
    pub unit: ModtranUnit,
}

impl NamedColumns<'_> {
    fn get(&self, aliases: &[&str]) -> Option<&Vec<f64>> {
        self.columns
            .iter()
            .find(|(n, _)| aliases.iter().any(|a| n == a))
            .map(|(_, v)| v)
    }
    fn require(&self, aliases: &[&str]) -> Result<&Vec<f64>> {
        self.get(aliases).ok_or_else(|| {
            Loc::new(self.path, 0).err(
                aliases[0],
                format!(
                    "missing column (accepted names {aliases:?}; found {:?})",
                    self.columns
                        .iter()
                        .map(|c| c.0.as_str())
                        .collect::<Vec<_>>()
                ),
            )
        })
    }
    /// Wavelength grid (nm) and the permutation to increasing wavelength.
    fn grid(&self) -> Result<(Vec<f64>, Vec<usize>)> {
        let x = self.require(AXIS)?;
        if x.is_empty() {
            return Err(Loc::new(self.path, 0).err("spectral axis", "no spectral points"));
        }
        if let Some(i) = x.iter().position(|v| *v <= 0.0) {
            return Err(Loc::new(self.path, 0).err(
                "spectral axis",
                format!("non-positive value {} in row {}", x[i], i + 1),
            ));
        }
        let nm: Vec<f64> = x.iter().map(|&v| self.axis.to_nm(v)).collect();
        let order = increasing_order(&nm);
        let sorted = permute(&nm, &order);
        if sorted.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Loc::new(self.path, 0).err("spectral axis", "repeated spectral points"));
        }
        Ok((sorted, order))
    }
    fn density(&self, v: &[f64], order: &[usize], nm: &[f64]) -> Vec<f64> {
        permute(v, order)
            .iter()
            .zip(nm)
            .map(|(x, &w)| x * self.unit.factor(self.axis, w))
            .collect()
    }

    /// A radiance run (needs TOTAL_RAD).
    pub fn radiance_run(&self) -> Result<RadianceRun> {
        let (nm, order) = self.grid()?;
        let opt_density = |a: &[&str]| self.get(a).map(|v| self.density(v, &order, &nm));
        Ok(RadianceRun {
            source: self.path.to_path_buf(),
            total_radiance: self.density(self.require(TOTAL_RAD)?, &order, &nm),
            direct_ground_radiance: opt_density(DRCT_RFLT),
            los_transmittance: self.get(TOT_TRANS).map(|v| permute(v, &order)),
            toa_sun_w_m2_um: opt_density(TOA_SUN),
            wavelength_nm: nm,
            ..RadianceRun::default()
        })
    }

    /// A transmitted-solar run (needs SOL_TR and SOLAR).
    pub fn solar_run(&self) -> Result<SolarRun> {
        let (nm, order) = self.grid()?;
        Ok(SolarRun {
            source: self.path.to_path_buf(),
            transmitted_w_m2_um: self.density(self.require(SOL_TR)?, &order, &nm),
            toa_w_m2_um: self.density(self.require(SOLAR)?, &order, &nm),
            wavelength_nm: nm,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    #[test]
    fn names_normalise() {
        assert_eq!(normalise("SOL@OBS"), "SOL_AT_OBS");
        assert_eq!(normalise("BBODY_T[K]"), "BBODY_T");
        assert_eq!(normalise("Freq (cm-1)"), "FREQ");
        assert_eq!(normalise("SOL TR"), "SOL_TR");
        assert_eq!(normalise("total_rad"), "TOTAL_RAD");
    }
}
