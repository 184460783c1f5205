//! JSON problem/solution records in the layout of the DISORT reference files
//! (`inputs` / `outputs` objects of `../shared/refs/disort/*.json`), used by `chimes rt solve`.
use crate::RtError;
use crate::problem::{Layer, OutputMode, PhaseFunction, Problem, Solution};
use serde::{Deserialize, Serialize};

/// Phase function of a layer: `{"type": "isotropic" | "rayleigh" | "hg" (+ "g") | "moments" (+ "moments")
/// | "haze_l" | "cloud_c1"}`. The two named Garcia–Siewert phase functions use the embedded moment
/// tables unless `moments` is given explicitly.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PhaseJson {
    #[serde(rename = "type")]
    pub kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub g: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub moments: Option<Vec<f64>>,
}

/// One layer record.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LayerJson {
    pub dtau: f64,
    pub ssa: f64,
    pub phase: PhaseJson,
}

/// The `inputs` object of a reference record.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ProblemJson {
    pub layers: Vec<LayerJson>,
    pub nstr: usize,
    #[serde(default)]
    pub nmom: Option<usize>,
    pub umu0: f64,
    #[serde(default)]
    pub phi0: f64,
    pub fbeam: f64,
    #[serde(default)]
    pub fisot: f64,
    #[serde(default)]
    pub albedo: f64,
    pub utau: Vec<f64>,
    #[serde(default)]
    pub umu: Vec<f64>,
    #[serde(default)]
    pub phi: Vec<f64>,
    /// `"fluxes"`, `"azimuth_averaged"` or `"full"` (default `"full"`, or `"fluxes"` without `umu`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode: Option<String>,
    /// DISORT's azimuth-series convergence criterion; accepted, the series is never truncated early.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub accur: Option<f64>,
    /// DISORT's switch of the intensity corrections (default true); see
    /// [`ProblemJson::intensity_correction`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub intensity_correction: Option<bool>,
    /// DISORT's choice of correction: true (the default here) is the Nakajima–Tanaka TMS/IMS of
    /// DISORT 2, the one implemented; false (DISORT 4's Buras–Emde–Mayer correction) is refused.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub old_intensity_correction: Option<bool>,
}

/// The `outputs` object.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SolutionJson {
    pub rfldir: Vec<f64>,
    pub rfldn: Vec<f64>,
    pub flup: Vec<f64>,
    pub uavg: Vec<f64>,
    pub uu: Vec<Vec<Vec<f64>>>,
}

#[derive(Deserialize)]
struct NamedMoments {
    haze_l: Vec<f64>,
    cloud_c1: Vec<f64>,
}

/// Legendre moments of the Garcia–Siewert (1985) Haze-L (`haze_l`) and Cloud C.1 (`cloud_c1`) phase functions.
pub fn named_moments(name: &str) -> Option<Vec<f64>> {
    let t: NamedMoments = serde_json::from_str(include_str!("../data/phase_moments.json")).ok()?;
    match name {
        "haze_l" => Some(t.haze_l),
        "cloud_c1" => Some(t.cloud_c1),
        _ => None,
    }
}

fn invalid(field: String, message: String) -> RtError {
    RtError::Invalid { field, message }
}

impl PhaseJson {
    fn to_phase(&self, field: &str) -> Result<PhaseFunction, RtError> {
        let need_no = |what: &str, present: bool| -> Result<(), RtError> {
            if present {
                Err(invalid(
                    format!("{field}.{what}"),
                    format!("not used by phase type '{}'", self.kind),
                ))
            } else {
                Ok(())
            }
        };
        match self.kind.as_str() {
            "isotropic" | "rayleigh" => {
                need_no("g", self.g.is_some())?;
                need_no("moments", self.moments.is_some())?;
                Ok(if self.kind == "isotropic" {
                    PhaseFunction::Isotropic
                } else {
                    PhaseFunction::Rayleigh
                })
            }
            "hg" => {
                need_no("moments", self.moments.is_some())?;
                let g = self.g.ok_or_else(|| {
                    invalid(
                        format!("{field}.g"),
                        "phase type 'hg' needs the asymmetry parameter g".into(),
                    )
                })?;
                Ok(PhaseFunction::HenyeyGreenstein { g })
            }
            "moments" | "haze_l" | "cloud_c1" => {
                need_no("g", self.g.is_some())?;
                match (&self.moments, named_moments(&self.kind)) {
                    (Some(m), _) => Ok(PhaseFunction::Moments(m.clone())),
                    (None, Some(m)) => Ok(PhaseFunction::Moments(m)),
                    (None, None) => Err(invalid(
                        format!("{field}.moments"),
                        "phase type 'moments' needs the list of Legendre moments chi_0..chi_n"
                            .into(),
                    )),
                }
            }
            other => Err(invalid(
                format!("{field}.type"),
                format!(
                    "unknown phase type '{other}'; expected isotropic, rayleigh, hg, moments, haze_l or cloud_c1"
                ),
            )),
        }
    }
}

impl ProblemJson {
    /// Converts to a [`Problem`] (validated later by the solver).
    /// Whether the intensity corrections apply, from `intensity_correction` and
    /// `old_intensity_correction` (pass it to [`Solver::set_intensity_correction`](crate::Solver::set_intensity_correction)).
    /// Every record of `../shared/refs/disort` has both true: TMS/IMS as in disotest.
    pub fn intensity_correction(&self) -> Result<bool, RtError> {
        match (self.intensity_correction, self.old_intensity_correction) {
            (Some(false), _) => Ok(false),
            (_, Some(false)) => Err(invalid(
                "old_intensity_correction".into(),
                "only the Nakajima-Tanaka TMS/IMS correction of DISORT 2 (old_intensity_correction \
                 = true) is implemented, not the DISORT 4 Buras-Emde-Mayer correction; set it to \
                 true, or intensity_correction = false for no correction"
                    .into(),
            )),
            _ => Ok(true),
        }
    }

    pub fn to_problem(&self) -> Result<Problem, RtError> {
        let layers = self
            .layers
            .iter()
            .enumerate()
            .map(|(i, l)| {
                Ok(Layer {
                    dtau: l.dtau,
                    ssa: l.ssa,
                    phase: l.phase.to_phase(&format!("layers[{i}].phase"))?,
                })
            })
            .collect::<Result<Vec<_>, RtError>>()?;
        let mode = match self.mode.as_deref() {
            None if self.umu.is_empty() => OutputMode::FluxesOnly,
            None | Some("full") => OutputMode::Full,
            Some("fluxes") => OutputMode::FluxesOnly,
            Some("azimuth_averaged") => OutputMode::FluxesAndAzimuthAveraged,
            Some(o) => {
                return Err(invalid(
                    "mode".into(),
                    format!("unknown mode '{o}'; expected fluxes, azimuth_averaged or full"),
                ));
            }
        };
        Ok(Problem {
            layers,
            nstr: self.nstr,
            nmom: self.nmom,
            umu0: self.umu0,
            phi0_deg: self.phi0,
            fbeam: self.fbeam,
            fisot: self.fisot,
            albedo: self.albedo,
            utau: self.utau.clone(),
            umu: self.umu.clone(),
            phi_deg: self.phi.clone(),
            mode,
        })
    }
}

impl From<&Solution> for SolutionJson {
    fn from(s: &Solution) -> Self {
        SolutionJson {
            rfldir: s.rfldir.clone(),
            rfldn: s.rfldn.clone(),
            flup: s.flup.clone(),
            uavg: s.uavg.clone(),
            uu: s.uu.clone(),
        }
    }
}
