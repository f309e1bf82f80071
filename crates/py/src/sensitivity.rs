//! `vdamp._vdamp.sensitivity`: the paper's elementary effect analysis of `vdamp sensitivity` (the core's
//! [`vdamp_core::sensitivity`]), one flat record per condition and parameter in the order of the CLI's JSON
//! (`vdamp-sensitivity-1`): `condition`, `parameter`, `unit`, `note`, `base_value`, `error`, and per metric
//! `m` of [`METRICS`] `base_m`, `low_m`, `high_m` and `effect_m` (`None` where a perturbed crossing
//! failed). The pure-Python `vdamp.sensitivity` wraps the list so that `.to_pandas()` gives a DataFrame.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use vdamp_core::sensitivity::{elementary_effects, RunError, SensitivityConfig, Values, METRICS};
use vdamp_core::Scenario;

use crate::errors::{core_error, parameter_named, refusal};

/// The study of one or more damper conditions as records.
#[pyfunction]
#[pyo3(signature = (condition = None, speed_kmh = 8.73, step = 0.1, *, vehicle = None))]
fn sensitivity<'py>(
    py: Python<'py>,
    condition: Option<&Bound<'py, PyAny>>,
    speed_kmh: f64,
    step: f64,
    vehicle: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    if !(step > 0.0 && step <= 0.5) {
        return Err(parameter_named(py, format!("step {step}: must be in (0, 0.5]"), "step", step));
    }
    let mut names: Vec<String> = match condition {
        None => vec!["intact".to_string()],
        Some(c) if c.cast::<PyString>().is_ok() => vec![c.extract()?],
        Some(c) => c.extract()?,
    };
    names.dedup();
    let mut conditions = Vec::with_capacity(names.len());
    for name in names {
        let state = crate::simulate::CONDITIONS.iter().find(|(n, _)| *n == name).map(|c| c.1).ok_or_else(|| {
            let known: Vec<&str> = crate::simulate::CONDITIONS.iter().map(|c| c.0).collect();
            parameter_named(py, format!("unknown condition {name:?} (known: {})", known.join(", ")), "condition", &name)
        })?;
        conditions.push((name, state));
    }
    let vehicle = crate::simulate::vehicle(py, vehicle)?;
    let limits = crate::check::limits(None)?.limits();
    let cfg = SensitivityConfig { relative_step: step, ..SensitivityConfig::paper(limits) };
    let studies = py.detach(|| {
        conditions
            .iter()
            .map(|(_, state)| {
                let scenario = Scenario { speed_kmh, damper_state: *state, ..Scenario::default() };
                elementary_effects(&vehicle, &scenario, &cfg)
            })
            .collect::<Vec<_>>()
    });
    let records = PyList::empty(py);
    for ((name, _), study) in conditions.iter().zip(studies) {
        let effects = study.map_err(|e| match e {
            RunError::Simulation(e) => core_error(py, &e),
            RunError::Refused(r) => refusal(py, &r, None),
        })?;
        for e in &effects {
            let d = PyDict::new(py);
            d.set_item("condition", name)?;
            d.set_item("parameter", &e.parameter.name)?;
            d.set_item("unit", e.parameter.unit)?;
            d.set_item("note", e.parameter.note)?;
            d.set_item("base_value", e.base_value)?;
            d.set_item("error", e.error())?;
            let effect = e.elasticity();
            let sides: [(&str, Option<&Values>); 4] = [
                ("base", Some(&e.base)),
                ("low", e.low.as_ref().ok()),
                ("high", e.high.as_ref().ok()),
                ("effect", effect.as_ref()),
            ];
            for (side, values) in sides {
                for (i, (metric, _)) in METRICS.iter().enumerate() {
                    d.set_item(format!("{side}_{metric}"), values.map(|v| v[i]))?;
                }
            }
            records.append(d)?;
        }
    }
    Ok(records)
}

/// Adds `sensitivity`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sensitivity, m)?)?;
    Ok(())
}
