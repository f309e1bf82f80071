//! `vdamp.Evaluator`, the streaming criterion for code that reads a sensor itself (one sample at a time, fixed
//! memory, the batch `check`'s numbers), and `vdamp.esd`, the criterion's energy spectral density.

use numpy::PyArray1;
use pyo3::prelude::*;
use vdamp_core::criterion::{Evaluation, Refusal};
use vdamp_core::evaluator::StreamingEvaluator;
use vdamp_core::signal::EsdPlan;
use vdamp_core::Sample;

use crate::check::{Judged, PyCheckResult, ReportSettings};
use crate::convert::f64_vec;
use crate::errors::{parameter, parameter_named};
use crate::log::Failure;

/// Smallest window a crossing fits in (0.5 s approach + 3 s), samples.
const MIN_CAPACITY: usize = 400;
/// Largest window accepted (10,000 s at 100 Hz, ~1 GB), samples.
const MAX_CAPACITY: usize = 1_000_000;

/// Streaming evaluator: push samples as the box records them; the crossing's result comes back once.
#[pyclass(module = "vdamp", name = "Evaluator")]
pub struct PyEvaluator {
    inner: StreamingEvaluator,
    method: &'static str,
    wheelbase_m: f64,
    capacity: usize,
    raise_on_refusal: bool,
    finished: bool,
    report: std::sync::Arc<ReportSettings>,
}

impl PyEvaluator {
    fn result(&mut self, py: Python<'_>, result: &Result<Evaluation, Refusal>) -> PyResult<PyCheckResult> {
        self.finished = true;
        let outcome = match result {
            Ok(e) => {
                let samples = self.inner.samples();
                Ok(Judged::new(
                    &vdamp_core::judge::Judged {
                        evaluation: *e,
                        warnings: vdamp_core::judge::warnings_of(e, samples.iter().all(|s| s.az.is_finite())),
                    },
                    samples,
                    self.inner.evaluator(),
                ))
            }
            Err(r) => Err(Failure::Refusal(*r)),
        };
        PyCheckResult::new(py, None, self.method, outcome, self.raise_on_refusal, self.report.clone())
    }
}

#[pymethods]
impl PyEvaluator {
    #[new]
    #[pyo3(signature = (
        wheelbase_m, *, limits = None, method = None, capacity = 1500, raise_on_refusal = false, box_side = "left"
    ))]
    fn new(
        py: Python<'_>,
        wheelbase_m: f64,
        limits: Option<&Bound<'_, PyAny>>,
        method: Option<&str>,
        capacity: i64,
        raise_on_refusal: bool,
        box_side: &str,
    ) -> PyResult<Self> {
        let capacity = crate::errors::count(py, "capacity", capacity)?;
        vdamp_core::judge::check_wheelbase_override(wheelbase_m)
            .map_err(|e| parameter_named(py, format!("wheelbase_m {e}"), "wheelbase_m", wheelbase_m))?;
        if !(MIN_CAPACITY..=MAX_CAPACITY).contains(&capacity) {
            return Err(parameter_named(
                py,
                format!("capacity {capacity}: must be between {MIN_CAPACITY} and {MAX_CAPACITY} samples"),
                "capacity",
                capacity,
            ));
        }
        let (limits, source) = crate::check::limits_with_source(limits)?;
        let method = crate::check::judging_method(py, &limits, method)?;
        let cfg = crate::check::criterion_config(py, box_side)?;
        let report = ReportSettings::new(&limits, source, &method, cfg);
        let mut inner = StreamingEvaluator::new(cfg, limits.limits(), wheelbase_m, capacity);
        let name = method.name();
        inner.set_method(method);
        Ok(Self { inner, method: name, wheelbase_m, capacity, raise_on_refusal, finished: false, report })
    }

    /// Takes one 100 Hz sample; returns the result once, when the crossing is complete, else None.
    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        py: Python<'_>,
        t: f64,
        ax: f64,
        ay: f64,
        az: f64,
        wx: f64,
        wy: f64,
        wz: f64,
    ) -> PyResult<Option<PyCheckResult>> {
        match self.inner.push(Sample { t, ax, ay, az, wx, wy, wz }) {
            None => Ok(None),
            Some(result) => self.result(py, &result).map(Some),
        }
    }

    /// Takes many samples (seven equal-length arrays); returns the result if the crossing completed among
    /// them (samples after it are not taken), else None.
    #[allow(clippy::too_many_arguments)]
    fn push_many(
        &mut self,
        py: Python<'_>,
        t: &Bound<'_, PyAny>,
        ax: &Bound<'_, PyAny>,
        ay: &Bound<'_, PyAny>,
        az: &Bound<'_, PyAny>,
        wx: &Bound<'_, PyAny>,
        wy: &Bound<'_, PyAny>,
        wz: &Bound<'_, PyAny>,
    ) -> PyResult<Option<PyCheckResult>> {
        let names = ["t", "ax", "ay", "az", "wx", "wy", "wz"];
        let mut columns = Vec::with_capacity(7);
        for (value, name) in [t, ax, ay, az, wx, wy, wz].into_iter().zip(names) {
            columns.push(f64_vec(value, name)?);
        }
        let n = columns[0].len();
        if let Some((c, name)) = columns.iter().zip(names).find(|(c, _)| c.len() != n) {
            return Err(parameter(format!("`{name}` has {} samples, `t` has {n}", c.len())));
        }
        let inner = &mut self.inner;
        let result = py.detach(|| {
            (0..n).find_map(|i| {
                let c = |k: usize| columns[k][i];
                inner.push(Sample { t: c(0), ax: c(1), ay: c(2), az: c(3), wx: c(4), wy: c(5), wz: c(6) })
            })
        });
        result.map(|r| self.result(py, &r)).transpose()
    }

    /// The stream has ended: the result for what the window holds, judged as `check` judges a log that ends
    /// there; None if the result was returned already.
    fn finish(&mut self, py: Python<'_>) -> PyResult<Option<PyCheckResult>> {
        if self.finished {
            return Ok(None);
        }
        let inner = &mut self.inner;
        let result = py.detach(|| inner.finish());
        result.map(|r| self.result(py, &r)).transpose()
    }

    /// Forgets everything pushed so far, ready for the next crossing.
    fn reset(&mut self) {
        self.inner.reset();
        self.finished = false;
    }

    /// Whether the result has been returned (further samples are ignored until `reset`).
    #[getter]
    fn finished(&self) -> bool {
        self.finished
    }

    /// The method the verdict comes from: `combined` or `paper_esd`.
    #[getter]
    fn method(&self) -> &'static str {
        self.method
    }

    /// The wheelbase the crossing is judged with, m.
    #[getter]
    fn wheelbase_m(&self) -> f64 {
        self.wheelbase_m
    }

    /// Samples the window holds at most.
    #[getter]
    fn capacity(&self) -> usize {
        self.capacity
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Evaluator(wheelbase_m={}, {} of {} samples held{})",
            self.wheelbase_m,
            self.inner.len(),
            self.capacity,
            if self.finished { ", finished" } else { "" }
        )
    }
}

/// The criterion's energy spectral density `|dt·X(f)|²` of `x` zero-padded (or cut) to `n` samples, bins
/// `0..=n/2`, bin `k` at `k / (n·dt)` Hz.
#[pyfunction]
#[pyo3(signature = (x, dt = 0.01, n = 512))]
fn esd(py: Python<'_>, x: &Bound<'_, PyAny>, dt: f64, n: i64) -> PyResult<Py<PyArray1<f64>>> {
    let n = crate::errors::count(py, "n", n)?;
    if !(2..=1 << 24).contains(&n) || !n.is_power_of_two() {
        return Err(parameter_named(py, format!("n {n}: must be a power of two from 2 to 2**24"), "n", n));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(parameter_named(py, format!("dt {dt}: must be a finite number > 0"), "dt", dt));
    }
    let x = f64_vec(x, "x")?;
    let out = py.detach(|| {
        let mut plan = EsdPlan::new(n, dt);
        let mut out = vec![0.0; n / 2 + 1];
        plan.esd(&x, &mut out);
        out
    });
    Ok(PyArray1::from_vec(py, out).unbind())
}

/// Adds `Evaluator` and `esd`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEvaluator>()?;
    m.add_function(wrap_pyfunction!(esd, m)?)?;
    Ok(())
}
