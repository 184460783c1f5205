//! Parameter values at which a parametric source (the embedded model, a chimes LUT) is evaluated: the
//! `parameters` object of a fit's `fit.json` (dotted name → value) and explicit `name = value` tables.
use crate::error::{ChimesError, Result};
use std::collections::BTreeMap;
use std::path::Path;

/// The `parameters` of a `fit.json` written by `chimes fit` (or any JSON with such an object), in name order.
pub fn read_fit_parameters(path: &Path) -> Result<Vec<(String, f64)>> {
    let text = std::fs::read_to_string(path).map_err(|e| ChimesError::io(path, e))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        ChimesError::format(path, format!("line {}", e.line()), format!("not JSON: {e}"))
    })?;
    let obj = v
        .get("parameters")
        .and_then(|p| p.as_object())
        .ok_or_else(|| {
            ChimesError::format(
                path,
                "field \"parameters\"",
                "missing: expected an object of dotted parameter name → number (as chimes fit writes)",
            )
        })?;
    obj.iter()
        .map(|(k, val)| {
            val.as_f64().map(|x| (k.clone(), x)).ok_or_else(|| {
                ChimesError::format(path, format!("field \"parameters.{k}\""), "not a number")
            })
        })
        .collect()
}

/// `base` with the values of `over` replacing or adding names (`over` wins), in name order.
pub fn merged(base: Vec<(String, f64)>, over: &BTreeMap<String, f64>) -> Vec<(String, f64)> {
    let mut m: BTreeMap<String, f64> = base.into_iter().collect();
    m.extend(over.iter().map(|(k, v)| (k.clone(), *v)));
    m.into_iter().collect()
}
