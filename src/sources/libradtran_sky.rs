//! Downwelling sky radiance from a libRadtran `uvspec` run in its standard output format (no `output_user`),
//! with `umu` < 0 (radiance arriving from above: the sensor looks up), several `phi`, and one output level
//! `zout sur`. Template: [`SKY_INPUT_TEMPLATE`], `docs/rt-sources.md`.
//!
//! Layout read (the DISORT-family block format of the libRadtran user guide), per wavelength:
//! ```text
//! lambda edir edn eup uavgdir uavgdn uavgup
//!                        phi(0)      …  phi(m)
//! umu(0) u0u(umu(0)) uu(umu(0),phi(0)) … uu(umu(0),phi(m))
//! …
//! umu(n) u0u(umu(n)) uu(umu(n),phi(0)) … uu(umu(n),phi(m))
//! ```
//! Without `phi` the phi line is absent and each umu line holds `umu u0u` only (an azimuthally uniform
//! sky). Rows with `umu` > 0 (upwelling radiance) are skipped.
//!
//! Angles: a direction with `umu` < 0 has zenith θ = acos(−umu); libRadtran's `phi = phi0` is the sensor
//! looking towards the sun, so the direction's azimuth (clockwise from north) is
//! `sun_azimuth + (phi − phi0)`. A run over half the circle (phi from phi0 to phi0 + 180°, using the
//! symmetry of a plane-parallel atmosphere about the solar principal plane) is mirrored to the full circle.
//! Physics check: the dome's cosine integral against the run's own `edn` (reported by [`import_sky`]).
use super::SkyRadiance;
use super::text::{Loc, parse_num, read_text, tokens};
use crate::error::{ChimesError, Result};
use std::fmt::Write as _;
use std::path::Path;

/// Options of a sky-radiance import.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SkyRunOptions {
    /// `phi0` of the run, degrees.
    pub phi0_deg: f64,
    /// Solar azimuth of the scene, degrees clockwise from north.
    pub sun_azimuth_deg: f64,
    /// Factor from the output unit to W m⁻² (sr⁻¹) µm⁻¹ (1 for mW m⁻² nm⁻¹).
    pub unit_factor: f64,
}

impl Default for SkyRunOptions {
    fn default() -> Self {
        Self {
            phi0_deg: 0.0,
            sun_azimuth_deg: 180.0,
            unit_factor: 1.0,
        }
    }
}

/// A parsed sky run: the sky radiance and the run's own irradiances at the level.
#[derive(Debug, Clone, PartialEq)]
pub struct SkyRun {
    pub sky: SkyRadiance,
    /// Direct (`edir`) and diffuse downward (`edn`) irradiance per wavelength, W m⁻² µm⁻¹.
    pub e_dir_w_m2_um: Vec<f64>,
    pub e_dif_w_m2_um: Vec<f64>,
}

struct Block {
    lambda: f64,
    edir: f64,
    edn: f64,
    /// (umu, radiances per phi)
    rows: Vec<(f64, Vec<f64>)>,
}

/// Parse the text of one sky run.
pub fn parse_sky(path: &Path, text: &str, opts: &SkyRunOptions) -> Result<SkyRun> {
    let lines: Vec<(usize, Vec<&str>)> = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim_start().starts_with('#'))
        .map(|(i, l)| (i + 1, tokens(l)))
        .filter(|(_, t)| !t.is_empty())
        .collect();
    let mut blocks: Vec<Block> = Vec::new();
    let mut phi: Option<Vec<f64>> = None;
    let mut i = 0;
    while i < lines.len() {
        let (ln, toks) = (&lines[i].0, &lines[i].1);
        let loc = Loc::new(path, *ln);
        if toks.len() < 3 {
            return Err(loc.err(
                "lambda edir edn",
                format!(
                    "expected the irradiance line `lambda edir edn eup uavgdir uavgdn uavgup`, found {} values",
                    toks.len()
                ),
            ));
        }
        let lambda = parse_num(toks[0], &loc, "lambda")?;
        if !(lambda > 1.0) {
            return Err(loc.err(
                "lambda",
                format!(
                    "{lambda} is not a wavelength in nm (an irradiance line was expected here)"
                ),
            ));
        }
        let edir = parse_num(toks[1], &loc, "edir")? * opts.unit_factor;
        let edn = parse_num(toks[2], &loc, "edn")? * opts.unit_factor;
        i += 1;
        // The phi line is there when the line after it is longer by two (umu, u0u).
        let has_phi = match (lines.get(i), lines.get(i + 1)) {
            (Some(a), Some(b)) => b.1.len() == a.1.len() + 2,
            _ => false,
        };
        let n_phi = if has_phi {
            let (pl, pt) = (&lines[i].0, &lines[i].1);
            let ploc = Loc::new(path, *pl);
            let p: Vec<f64> = pt
                .iter()
                .map(|t| parse_num(t, &ploc, "phi"))
                .collect::<Result<_>>()?;
            if p.windows(2).any(|w| !(w[1] > w[0])) || p.iter().any(|x| !(0.0..=360.0).contains(x))
            {
                return Err(ploc.err("phi", "phi must increase strictly within [0, 360]"));
            }
            if phi.is_none() && !blocks.is_empty() {
                return Err(ploc.err("phi", "a phi line appears after wavelengths without one"));
            }
            match &phi {
                Some(q) if q != &p => {
                    return Err(
                        ploc.err("phi", "the phi angles differ from the first wavelength's")
                    );
                }
                _ => phi = Some(p),
            }
            i += 1;
            phi.as_ref().map_or(0, |p| p.len())
        } else {
            if phi.is_some() {
                return Err(loc.err("phi", "a phi line was expected after this irradiance line"));
            }
            0
        };
        let width = if has_phi { 2 + n_phi } else { 2 };
        let mut rows = Vec::new();
        while let Some((rl, rt)) = lines.get(i) {
            let rloc = Loc::new(path, *rl);
            let umu = parse_num(rt[0], &rloc, "umu")?;
            if umu.abs() > 1.0 {
                break; // the next wavelength's irradiance line
            }
            if rt.len() != width {
                return Err(rloc.err(
                    "uu",
                    format!(
                        "expected {width} values (umu u0u{}), found {}",
                        if has_phi { " and one uu per phi" } else { "" },
                        rt.len()
                    ),
                ));
            }
            if umu == 0.0 {
                return Err(rloc.err("umu", "umu must not be 0"));
            }
            let vals: Vec<f64> = if has_phi {
                rt[2..]
                    .iter()
                    .map(|t| parse_num(t, &rloc, "uu"))
                    .collect::<Result<_>>()?
            } else {
                vec![parse_num(rt[1], &rloc, "u0u")?]
            };
            if vals.iter().any(|v| *v < 0.0) {
                return Err(rloc.err("uu", "negative radiance"));
            }
            rows.push((umu, vals.iter().map(|v| v * opts.unit_factor).collect()));
            i += 1;
        }
        if let Some(prev) = blocks.last()
            && !(lambda > prev.lambda)
        {
            return Err(loc.err(
                "lambda",
                format!(
                    "wavelength {lambda} nm does not increase (several zout levels? the sky run needs one: `zout sur`)"
                ),
            ));
        }
        blocks.push(Block {
            lambda,
            edir,
            edn,
            rows,
        });
    }
    assemble(path, blocks, phi, opts)
}

fn assemble(
    path: &Path,
    blocks: Vec<Block>,
    phi: Option<Vec<f64>>,
    opts: &SkyRunOptions,
) -> Result<SkyRun> {
    let whole = Loc::new(path, 0);
    let first = blocks
        .first()
        .ok_or_else(|| whole.err("lambda", "no data"))?;
    // Downward-travelling radiance (umu < 0), in increasing zenith angle.
    let mut down: Vec<(usize, f64)> = first
        .rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.0 < 0.0)
        .map(|(k, r)| (k, (-r.0).acos().to_degrees()))
        .collect();
    if down.is_empty() {
        return Err(whole.err(
            "umu",
            "no umu < 0 (radiance from the sky: the sensor looking up) in the run",
        ));
    }
    down.sort_by(|a, b| a.1.total_cmp(&b.1));
    let umus: Vec<f64> = first.rows.iter().map(|r| r.0).collect();
    for b in &blocks {
        if b.rows.iter().map(|r| r.0).collect::<Vec<_>>() != umus {
            return Err(whole.err(
                "umu",
                format!(
                    "the umu rows at {} nm differ from the first wavelength's",
                    b.lambda
                ),
            ));
        }
    }
    // Azimuth of each phi column relative to the sun (a half-circle run is mirrored).
    let rel: Vec<f64> = phi
        .as_deref()
        .unwrap_or(&[0.0])
        .iter()
        .map(|p| p - opts.phi0_deg)
        .collect();
    let sky = super::sky::sky_from_relative_azimuths(
        blocks.iter().map(|b| b.lambda).collect(),
        down.iter().map(|d| d.1).collect(),
        &rel,
        opts.sun_azimuth_deg,
        |w, iz, j| blocks[w].rows[down[iz].0].1[j],
    )
    .map_err(|e| whole.err("uu", format!("the sky read is not a valid dome: {e}")))?;
    Ok(SkyRun {
        sky,
        e_dir_w_m2_um: blocks.iter().map(|b| b.edir).collect(),
        e_dif_w_m2_um: blocks.iter().map(|b| b.edn).collect(),
    })
}

/// Read one sky run.
pub fn read_sky(path: &Path, opts: &SkyRunOptions) -> Result<SkyRun> {
    parse_sky(path, &read_text(path)?, opts)
}

/// Largest relative difference between the dome's cosine integral and the run's `edn` over the
/// wavelengths where `edn` > 0 (the integral is taken with the radiance constant over cells whose edges are
/// midway between the zeniths given, so a coarse umu grid shows up here).
pub fn energy_mismatch(run: &SkyRun) -> f64 {
    run.sky
        .diffuse_irradiance_w_m2_um()
        .iter()
        .zip(&run.e_dif_w_m2_um)
        .filter(|(_, e)| **e > 0.0)
        .map(|(d, e)| (d / e - 1.0).abs())
        .fold(0.0, f64::max)
}

/// Read a sky run and check its energy: the dome's cosine integral must match `edn` within
/// `max_mismatch` (relative), else an error says by how much.
pub fn import_sky(path: &Path, opts: &SkyRunOptions, max_mismatch: f64) -> Result<SkyRun> {
    let run = read_sky(path, opts)?;
    let m = energy_mismatch(&run);
    if m > max_mismatch {
        return Err(ChimesError::format(
            path,
            "uu",
            format!(
                "the sky's cosine integral differs from edn by {:.1} % (more than {:.1} %): add umu values \
                 down to the horizon (e.g. −0.05) and phi over the whole half circle",
                100.0 * m,
                100.0 * max_mismatch
            ),
        ));
    }
    Ok(run)
}

/// Write `sky` (directions above the horizon, azimuths clockwise from north) as a uvspec sky run with the
/// given irradiances, `phi0` = `opts.phi0_deg`: umu = −cos θ in increasing order, phi = phi0 + (azimuth −
/// sun azimuth) sorted within [0, 360), mW m⁻² nm⁻¹ (= W m⁻² µm⁻¹).
pub fn write_sky(sky: &SkyRadiance, e_dir: &[f64], e_dif: &[f64], opts: &SkyRunOptions) -> String {
    let mut phis: Vec<(f64, usize)> = sky
        .azimuth_deg
        .iter()
        .enumerate()
        .map(|(j, a)| {
            (
                (opts.phi0_deg + a - opts.sun_azimuth_deg).rem_euclid(360.0),
                j,
            )
        })
        .collect();
    phis.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut o = String::new();
    for (w, &l) in sky.wavelength_nm.iter().enumerate() {
        let _ = writeln!(
            o,
            "{l:9.3} {:12.6e} {:12.6e} {:12.6e} {:12.6e} {:12.6e} {:12.6e}",
            e_dir[w],
            e_dif[w],
            0.0,
            e_dir[w] / (4.0 * std::f64::consts::PI),
            e_dif[w] / (2.0 * std::f64::consts::PI),
            0.0
        );
        let _ = write!(o, "{:24}", "");
        for (p, _) in &phis {
            let _ = write!(o, " {p:12.6}");
        }
        o.push('\n');
        for iz in 0..sky.zenith_deg.len() {
            let umu = -sky.zenith_deg[iz].to_radians().cos();
            let vals: Vec<f64> = phis
                .iter()
                .map(|(_, j)| sky.radiance_w_m2_sr_um[sky.index(w, iz, *j)])
                .collect();
            let u0u = vals.iter().sum::<f64>() / vals.len() as f64;
            let _ = write!(o, "{umu:11.8} {u0u:12.6e}");
            for v in vals {
                let _ = write!(o, " {v:12.6e}");
            }
            o.push('\n');
        }
    }
    o
}

/// The documented uvspec input of the sky run (placeholders in braces): the same atmosphere as the
/// albedo-0/1 runs, albedo 0 (the renderer adds the ground's light itself), radiance looking up.
pub const SKY_INPUT_TEMPLATE: &str = "\
# chimes: libRadtran uvspec sky-radiance run (standard output, no output_user)
atmosphere_file ../data/atmmod/{afgl}.dat
source solar ../data/solar_flux/kurudz_1.0nm.dat   # mW m-2 nm-1
day_of_year {doy}
wavelength {start_nm} {end_nm}
mol_abs_param reptran fine
mol_modify H2O {h2o_mm} MM
mol_modify O3 {o3_du} DU
aerosol_default
aerosol_set_tau_at_wvl 550 {aot550}
altitude {ground_km}
sza {sza_deg}
phi0 {phi0_deg}           # give the same value to chimes (sky_phi0_deg)
albedo 0
zout sur
# looking up: umu < 0, from the zenith to near the horizon, increasing order
umu -1.0 -0.985 -0.940 -0.866 -0.766 -0.643 -0.500 -0.342 -0.174 -0.044
# phi = phi0 looks towards the sun; phi0 … phi0+180 is mirrored by chimes
phi {phi0_deg} {phi0+15} {phi0+30} … {phi0+180}
rte_solver disort
number_of_streams 16
";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn half_circle_run_is_mirrored_and_azimuths_follow_the_sun() {
        let text = "\
500.0 1.0 0.6 0.0 0.0 0.0 0.0
          0.0 90.0 180.0
-1.0 0.1 0.1 0.1 0.1
-0.5 0.2 0.3 0.2 0.1
";
        let o = SkyRunOptions {
            phi0_deg: 0.0,
            sun_azimuth_deg: 200.0,
            unit_factor: 1.0,
        };
        let r = parse_sky(Path::new("t.out"), text, &o).unwrap();
        assert_eq!(r.sky.zenith_deg.len(), 2);
        assert!((r.sky.zenith_deg[1] - 60.0).abs() < 1e-9);
        // relative 0, 90, 180, 270 → absolute 200, 290, 20, 110 sorted: 20, 110, 200, 290
        assert_eq!(r.sky.azimuth_deg, vec![20.0, 110.0, 200.0, 290.0]);
        let at = |a: usize| r.sky.radiance_w_m2_sr_um[r.sky.index(0, 1, a)];
        assert_eq!((at(0), at(1), at(2), at(3)), (0.1, 0.2, 0.3, 0.2));
    }
}
