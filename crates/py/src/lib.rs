//! Python bindings of chimes (`import chimes`): the very objects the Rust toolkit uses, nothing
//! re-implemented.
//!
//! * [`PyScenario`] wraps [`chimes::fit::Scenario`] (the `chimes fit` scenario TOML, its
//!   [`chimes::fit::FitProblem`] on the LUT or the direct model) together with the `[mcmc]`/`[prior.*]`
//!   sections read by `chimes mcmc`, so `log_posterior` is the posterior that command samples
//!   ([`chimes::mcmc::log_posterior`]: ln prior + ln L with ln L = −χ²/2 of the panel residuals).
//! * [`atmosphere`] runs [`chimes::atmosphere::compute`] on a configuration file and returns the columns of
//!   `chimes atmosphere` as numpy arrays.
//!
//! Built with maturin (`crates/py/pyproject.toml`, module name `chimes`); see the README's Python section.
use chimes::atmosphere::config::optical_depth_eq25;
use chimes::atmosphere::{AtmosphereConfig, compute};
use chimes::fit::identifiability::analyse;
use chimes::fit::{FitProblem, Scenario, ScenarioOptions, SolverConfig, run_fit};
use chimes::mcmc::{JointPrior, McmcSections, log_posterior};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Mutex;

pyo3::create_exception!(
    chimes,
    ChimesError,
    PyValueError,
    "An error reported by the chimes library (file, key or line and the expected form)."
);

fn err(e: impl std::fmt::Display) -> PyErr {
    ChimesError::new_err(e.to_string())
}

/// Python object from JSON text (`json.loads`), for the serde-serialisable reports.
fn from_json<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(err)?;
    py.import("json")?.call_method1("loads", (text,))
}

/// A parameter vector from any 1-D sequence of numbers (list, tuple, numpy array).
fn params(x: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    if let Ok(a) = x.cast::<PyArray1<f64>>() {
        return Ok(a.readonly().as_slice()?.to_vec());
    }
    x.extract::<Vec<f64>>()
}

/// A fit scenario (`chimes fit SCENARIO.toml`, see fits/README.md) with its free parameters, measured
/// panels, forward model (LUT or direct) and objective, plus the priors of `chimes mcmc`.
#[pyclass(name = "Scenario", module = "chimes", frozen)]
pub struct PyScenario {
    scenario: Scenario,
    mcmc: McmcSections,
    prior: JointPrior,
}

impl PyScenario {
    fn problem(&self) -> &FitProblem {
        &self.scenario.problem
    }

    /// [`log_posterior`] (ln prior + ln L, as `chimes mcmc`), the model failure as an error.
    fn log_posterior_of(&self, x: &[f64]) -> PyResult<f64> {
        let failure = Mutex::new(None);
        let post = log_posterior(&self.prior, |p: &[f64]| {
            self.problem().log_likelihood(p).unwrap_or_else(|e| {
                if let Ok(mut f) = failure.lock() {
                    *f = Some(e.to_string());
                }
                f64::NAN
            })
        });
        let v = post(x);
        drop(post);
        match failure.into_inner().ok().flatten() {
            Some(e) => Err(err(e)),
            None => Ok(v),
        }
    }

    /// Panel name → numpy array, one value per band, from per-panel vectors.
    fn per_panel<'py>(
        &self,
        py: Python<'py>,
        values: impl IntoIterator<Item = Vec<f64>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (panel, v) in self.problem().panels().iter().zip(values) {
            d.set_item(&panel.name, PyArray1::from_vec(py, v))?;
        }
        Ok(d)
    }
}

#[pymethods]
impl PyScenario {
    /// Load a scenario TOML exactly as `chimes fit` does. `no_lut` forces the direct model; a LUT is
    /// cached in `cache_dir` (default: the scenario's `[forward] cache_dir`, else none).
    #[staticmethod]
    #[pyo3(signature = (path, no_lut = false, cache_dir = None))]
    fn from_toml(
        py: Python<'_>,
        path: PathBuf,
        no_lut: bool,
        cache_dir: Option<PathBuf>,
    ) -> PyResult<Self> {
        py.detach(|| {
            let opts = ScenarioOptions { cache_dir, no_lut };
            let scenario = Scenario::load(&path, &opts).map_err(err)?;
            let mcmc = McmcSections::from_file(&path).map_err(err)?;
            let p = &scenario.problem;
            let prior = JointPrior::new(p.param_names(), p.bounds(), &mcmc.priors).map_err(err)?;
            Ok(Self {
                scenario,
                mcmc,
                prior,
            })
        })
    }

    /// Path of the scenario file.
    #[getter]
    fn path(&self) -> PathBuf {
        self.scenario.path.clone()
    }
    /// Dotted names of the free parameters.
    #[getter]
    fn names(&self) -> Vec<String> {
        self.problem().param_names().to_vec()
    }
    /// (min, max) of each free parameter.
    #[getter]
    fn bounds(&self) -> Vec<(f64, f64)> {
        self.problem().bounds().to_vec()
    }
    /// Start point of the local solvers.
    #[getter]
    fn start<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.problem().start())
    }
    /// Number of free parameters.
    #[getter]
    fn dim(&self) -> usize {
        self.problem().dim()
    }
    /// Panel names in scenario order.
    #[getter]
    fn panel_names(&self) -> Vec<String> {
        self.problem()
            .panels()
            .iter()
            .map(|p| p.name.clone())
            .collect()
    }
    /// Sensor band centres, nm.
    #[getter]
    fn band_centres_nm<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.problem().band_centres_nm().to_vec())
    }
    /// Measured band radiance per panel, W m⁻² sr⁻¹ µm⁻¹ (NaN where not measured).
    #[getter]
    fn measured<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let v = self
            .problem()
            .panels()
            .iter()
            .map(|p| p.radiance_w_m2_sr_um.clone());
        self.per_panel(py, v)
    }
    /// σ per band and panel, W m⁻² sr⁻¹ µm⁻¹.
    #[getter]
    fn sigma<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let v = self
            .problem()
            .panels()
            .iter()
            .map(|p| p.sigma_w_m2_sr_um.clone());
        self.per_panel(py, v)
    }
    /// Indices of the bands used by the objective, per panel.
    #[getter]
    fn used_bands<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for p in self.problem().panels() {
            d.set_item(&p.name, PyArray1::from_vec(py, p.used_bands.clone()))?;
        }
        Ok(d)
    }
    /// `"nrmse"` or `"chi2"`.
    #[getter]
    fn objective_kind(&self) -> &'static str {
        self.problem().objective_kind().as_str()
    }
    /// Description of the forward model (LUT or direct).
    #[getter]
    fn model(&self) -> String {
        self.problem().model().describe()
    }
    /// LUT report (nodes, build time, measured interpolation error) or None for the direct model.
    #[getter]
    fn lut<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.scenario
            .lut
            .as_ref()
            .map(|l| from_json(py, l))
            .transpose()
    }
    /// The scenario's `[fit]` settings.
    #[getter]
    fn solver_settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, self.scenario.solver())
    }
    /// The scenario's `[mcmc]` settings (defaults filled in), as used by `chimes mcmc`.
    #[getter]
    fn mcmc_settings<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &self.mcmc.mcmc)
    }
    /// The joint prior of `chimes mcmc` (bounds and one prior per parameter).
    #[getter]
    fn prior<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        from_json(py, &self.prior)
    }

    /// Modelled band radiance per panel at `x`, W m⁻² sr⁻¹ µm⁻¹: dict panel → numpy array (all bands).
    fn panel_radiance<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let x = params(x)?;
        let l = py
            .detach(|| self.problem().panel_radiance(&x))
            .map_err(err)?;
        self.per_panel(py, l)
    }
    /// The configured objective at `x` (minimised by `chimes fit`): weighted mean of 1 − NRMSE, or χ².
    fn objective(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        let x = params(x)?;
        py.detach(|| self.problem().objective(&x)).map_err(err)
    }
    /// χ² of the panel residuals over the used bands.
    fn chi2(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        let x = params(x)?;
        py.detach(|| self.problem().chi2(&x)).map_err(err)
    }
    /// (model − measured)/σ over the used bands, panels concatenated.
    fn residuals<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let x = params(x)?;
        let r = py.detach(|| self.problem().residuals(&x)).map_err(err)?;
        Ok(PyArray1::from_vec(py, r))
    }
    /// NRMSE goodness of fit (eq. A3; 1 = perfect) per panel: dict panel → float.
    fn nrmse<'py>(&self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyDict>> {
        let x = params(x)?;
        let v = py
            .detach(|| self.problem().nrmse_per_panel(&x))
            .map_err(err)?;
        let d = PyDict::new(py);
        for (name, value) in v {
            d.set_item(name, value)?;
        }
        Ok(d)
    }
    /// Gaussian log-likelihood −χ²/2.
    fn log_likelihood(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        let x = params(x)?;
        py.detach(|| self.problem().log_likelihood(&x)).map_err(err)
    }
    /// The log-posterior sampled by `chimes mcmc`: ln prior(x) + ln L(x); −inf outside the prior support
    /// (the model is then not evaluated). A model failure inside the support raises ChimesError.
    fn log_posterior(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        let x = params(x)?;
        py.detach(|| self.log_posterior_of(&x))
    }
    /// `log_posterior` of each row of a 2-D array (n, dim) → 1-D array (n); for `emcee`'s `vectorize=True`.
    fn log_posterior_batch<'py>(
        &self,
        py: Python<'py>,
        xs: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let xs = xs.as_array();
        if xs.ncols() != self.problem().dim() {
            return Err(err(format!(
                "{} columns for {} free parameters",
                xs.ncols(),
                self.problem().dim()
            )));
        }
        let rows: Vec<Vec<f64>> = xs.rows().into_iter().map(|r| r.to_vec()).collect();
        let v = py.detach(|| {
            rows.iter()
                .map(|x| self.log_posterior_of(x))
                .collect::<PyResult<Vec<f64>>>()
        })?;
        Ok(PyArray1::from_vec(py, v))
    }
    /// Run the scenario's fit (`chimes fit` without the output files). `method` and any `[fit]` key given
    /// as a keyword (max_iters, tolerance, multistart, seed, particles, swarm_iters, …) override the
    /// scenario. Returns the fit result as a dict (solver, names, parameters, objective, evaluations,
    /// wall_time_s, converged, reason, starts, trace).
    #[pyo3(signature = (method = None, **settings))]
    fn fit<'py>(
        &self,
        py: Python<'py>,
        method: Option<String>,
        settings: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let mut cfg = serde_json::to_value(self.scenario.solver()).map_err(err)?;
        if let Some(s) = settings {
            let text: String = py.import("json")?.call_method1("dumps", (s,))?.extract()?;
            let extra: serde_json::Value = serde_json::from_str(&text).map_err(err)?;
            if let (Some(obj), Some(extra)) = (cfg.as_object_mut(), extra.as_object()) {
                obj.extend(extra.clone());
            }
        }
        if let (Some(m), Some(obj)) = (method, cfg.as_object_mut()) {
            obj.insert("method".into(), serde_json::Value::String(m));
        }
        let solver: SolverConfig =
            serde_json::from_value(cfg).map_err(|e| err(format!("fit settings: {e}")))?;
        let result = py
            .detach(|| run_fit(self.problem(), &solver, false))
            .map_err(err)?;
        from_json(py, &result)
    }
    /// Identifiability at `x` (FD Hessian, Gauss–Newton covariance, correlations, condition numbers,
    /// degeneracy warnings, the Cw·R equivalent curve) as written to fit.json.
    fn identifiability<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let x = params(x)?;
        let id = py.detach(|| analyse(self.problem(), &x)).map_err(err)?;
        from_json(py, &id)
    }
    /// True when the problem runs on a LUT and the direct model is kept beside it.
    #[getter]
    fn has_direct(&self) -> bool {
        self.scenario.direct.is_some()
    }
    /// Objective of the direct model at `x` (the LUT scenario's optimum re-checked as `chimes fit` does).
    fn direct_objective(&self, py: Python<'_>, x: &Bound<'_, PyAny>) -> PyResult<f64> {
        let x = params(x)?;
        let direct = self.scenario.direct.as_ref().unwrap_or(self.problem());
        py.detach(|| direct.objective(&x)).map_err(err)
    }

    fn __repr__(&self) -> String {
        format!(
            "chimes.Scenario({:?}, free={:?}, objective={}, model={})",
            self.scenario.path.display().to_string(),
            self.problem().param_names(),
            self.problem().objective_kind().as_str(),
            self.problem().model().describe()
        )
    }
}

/// Every quantity of the embedded atmosphere model (`chimes atmosphere CONFIG.toml`; `"selene"` = the
/// paper's scene) as a dict column name → numpy array, the columns of the CSV that command writes
/// (plus `radiance_rho_<v>_w_m2_sr_um`, eq. 11, for each reflectance in `lambertian`).
#[pyfunction]
#[pyo3(signature = (config, lambertian = Vec::new()))]
fn atmosphere<'py>(
    py: Python<'py>,
    config: String,
    lambertian: Vec<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let spec = py
        .detach(|| {
            let cfg = if config == "selene" {
                AtmosphereConfig::selene()
            } else {
                AtmosphereConfig::from_file(&config)?
            };
            compute(&cfg)
        })
        .map_err(err)?;
    let d = PyDict::new(py);
    for (name, values) in spec.columns() {
        d.set_item(name, PyArray1::from_vec(py, values.to_vec()))?;
    }
    for rho in lambertian {
        let l = spec.radiance_lambertian(&[rho]).map_err(err)?;
        d.set_item(
            chimes::atmosphere::quantities::lambertian_column(rho),
            PyArray1::from_vec(py, l),
        )?;
    }
    Ok(d)
}

/// Cloud optical depth δ = 3 Cw R / (2 ρ_w r) of eq. 25 (Cw g m⁻³, R km, r µm).
#[pyfunction]
fn optical_depth(cw_g_m3: f64, thickness_km: f64, effective_radius_um: f64) -> f64 {
    optical_depth_eq25(cw_g_m3, thickness_km, effective_radius_um)
}

/// The chimes Python module.
#[pymodule]
#[pyo3(name = "chimes")]
fn chimes_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()?;
    m.add_function(wrap_pyfunction!(atmosphere, m)?)?;
    m.add_function(wrap_pyfunction!(optical_depth, m)?)?;
    m.add("ChimesError", m.py().get_type::<ChimesError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
