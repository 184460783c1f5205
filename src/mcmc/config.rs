//! The `[mcmc]` and `[prior."<param>"]` sections of a scenario (all keys optional):
//! ```toml
//! [mcmc]
//! walkers = 32            # ≥ 2 × free parameters
//! steps = 3000
//! seed = 1
//! move = "stretch"        # or "de" (differential evolution)
//! stretch_a = 2.0
//! init = "ball"           # "ball" around the fit optimum (or start) or "prior"
//! ball_scale = 1e-3       # ball sd as a fraction of each parameter's bound width
//! checkpoint_every = 100  # steps
//! burn_in = 500           # default: 2 × max tau
//! thin = 10               # default: min tau / 2
//! ```
use super::prior::PriorSpec;
use crate::error::{ChimesError, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

/// Where the walkers start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InitKind {
    /// A small Gaussian ball around the fit optimum (or the start point when no fit is run).
    Ball,
    /// Independent draws from the prior.
    Prior,
    /// Draws from the Gauss–Newton (Laplace) covariance at the fit optimum: a ball as wide as the posterior
    /// in every direction (needs the fit, i.e. not `--no-fit`).
    Covariance,
}

/// Which ensemble move.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MoveKind {
    Stretch,
    #[serde(alias = "differential-evolution")]
    De,
}

/// Sampler settings (`[mcmc]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct McmcConfig {
    pub walkers: usize,
    pub steps: usize,
    pub seed: u64,
    #[serde(rename = "move")]
    pub move_kind: MoveKind,
    pub stretch_a: f64,
    pub init: InitKind,
    pub ball_scale: f64,
    pub checkpoint_every: usize,
    pub burn_in: Option<usize>,
    pub thin: Option<usize>,
}

impl Default for McmcConfig {
    fn default() -> Self {
        Self {
            walkers: 32,
            steps: 3000,
            seed: 1,
            move_kind: MoveKind::Stretch,
            stretch_a: 2.0,
            init: InitKind::Ball,
            ball_scale: 1e-3,
            checkpoint_every: 100,
            burn_in: None,
            thin: None,
        }
    }
}

impl McmcConfig {
    /// Check the values that have a valid range.
    pub fn validate(&self) -> Result<()> {
        if self.steps == 0 {
            return Err(ChimesError::invalid("mcmc.steps", "must be at least 1"));
        }
        if !(self.stretch_a > 1.0 && self.stretch_a.is_finite()) {
            return Err(ChimesError::invalid(
                "mcmc.stretch_a",
                format!("must be > 1, got {}", self.stretch_a),
            ));
        }
        if !(self.ball_scale > 0.0 && self.ball_scale < 1.0) {
            return Err(ChimesError::invalid(
                "mcmc.ball_scale",
                format!("must be in (0, 1), got {}", self.ball_scale),
            ));
        }
        if self.checkpoint_every == 0 {
            return Err(ChimesError::invalid(
                "mcmc.checkpoint_every",
                "must be at least 1 step",
            ));
        }
        Ok(())
    }
}

/// The MCMC-related parts of a scenario file.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct McmcSections {
    pub mcmc: McmcConfig,
    /// `(parameter name, prior)` in file order.
    pub priors: Vec<(String, PriorSpec)>,
}

#[derive(Deserialize)]
struct Sections {
    #[serde(default)]
    mcmc: Option<McmcConfig>,
    #[serde(default)]
    prior: BTreeMap<String, PriorSpec>,
}

impl McmcSections {
    /// Parse the `[mcmc]` and `[prior.*]` tables of TOML text (other tables are ignored: they belong to the
    /// fit scenario). `path` is used in error messages.
    pub fn from_toml(text: &str, path: &Path) -> Result<Self> {
        let s: Sections = toml::from_str(text).map_err(|e| {
            let loc = e.span().map_or("[mcmc]/[prior]".to_string(), |sp| {
                format!(
                    "line {}",
                    text[..sp.start.min(text.len())].lines().count().max(1)
                )
            });
            ChimesError::format(path, loc, e.message().to_string())
        })?;
        let mcmc = s.mcmc.unwrap_or_default();
        mcmc.validate()?;
        Ok(Self {
            mcmc,
            priors: s.prior.into_iter().collect(),
        })
    }

    /// Read a scenario file.
    pub fn from_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| ChimesError::io(path, e))?;
        Self::from_toml(&text, path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_sections_and_ignores_the_rest() {
        let text = r#"
[geometry]
sensor_altitude_km = 0.944
[mcmc]
walkers = 16
move = "de"
[prior."aerosol.aot550"]
kind = "gaussian"
mean = 0.2
sd = 0.05
[prior."cloud.thickness_km"]
kind = "log-uniform"
"#;
        let s = McmcSections::from_toml(text, Path::new("s.toml")).unwrap();
        assert_eq!(s.mcmc.walkers, 16);
        assert_eq!(s.mcmc.move_kind, MoveKind::De);
        assert_eq!(s.mcmc.steps, 3000);
        assert_eq!(s.priors.len(), 2);
        assert_eq!(
            s.priors[0],
            (
                "aerosol.aot550".into(),
                PriorSpec::Gaussian {
                    mean: 0.2,
                    sd: 0.05
                }
            )
        );
    }

    #[test]
    fn typo_is_an_error_with_a_line() {
        let err = McmcSections::from_toml("[mcmc]\nwalker = 3\n", Path::new("s.toml"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("s.toml") && err.contains("walker"), "{err}");
        let err = McmcSections::from_toml("[prior.a]\nkind = \"cauchy\"\n", Path::new("s.toml"))
            .unwrap_err();
        assert!(err.to_string().contains("cauchy"), "{err}");
    }
}
