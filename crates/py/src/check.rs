//! `vdamp.check`: judge the dampers of logged crossings, as `vdamp check` does; the result classes
//! `CheckResult`, `AxleResult` and `Instants`, and the limit values.
//!
//! A log that cannot be judged (unreadable, refused by the reader, without a wheelbase, refused by the
//! criterion) gives, as in the CLI, a result with verdict `refused` and the reason, and the exception that
//! describes it in `error`; with `raise_on_refusal=True` that exception is raised instead. Invalid arguments
//! (limits, wheelbase, column mapping, units) always raise `ParameterError`.
//! `CheckResult.to_dict()` is the CLI's per-file JSON object (`vdamp-check-2`).

use std::path::PathBuf;

use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyList, PyMapping};
use vdamp_core::criterion::{AxleResult, CriterionConfig, Evaluation, Instants, Range};
use vdamp_core::evaluator::{Evaluator, Method, MethodName};
use vdamp_core::{Log, Sample};

use crate::errors::parameter;
use crate::log::{read_file, read_options, Failure, Layout, PyLog};
use vdamp_core::sweep::limits::LimitsError;

/// The limit values compiled in: `fixtures/limits/default.json`.
pub use vdamp_core::judge::DEFAULT_LIMITS_JSON as DEFAULT_LIMITS;
use vdamp_core::judge::{Judge, Record, Rejection, DEFAULT_LIMITS_SOURCE};

/// A limit-value file (`fixtures/limits/default.json`, or what `vdamp sweep` writes), read by the core's rules.
pub use vdamp_core::sweep::limits::LimitsInput as LimitsFile;

/// Parses and checks a limits file's text, naming `source` in errors (the CLI's rules).
///
/// # Errors
/// `ParameterError` for invalid JSON, an unknown method, a combined method without its model, or limits
/// that are not finite and positive.
pub fn parse_limits(text: &str, source: &str) -> PyResult<LimitsFile> {
    vdamp_core::sweep::limits::parse_limits(text, source).map_err(|e| parameter(e.to_string()))
}

/// The method to judge with: `choice` (`paper_esd` or `combined`) or the file's own.
///
/// # Errors
/// `ParameterError` for an unknown method (naming `method`), or `combined` with a file that has no model.
pub fn judging_method(py: Python<'_>, limits: &LimitsFile, choice: Option<&str>) -> PyResult<Method> {
    let choice = choice.map(|name| method_name(py, name)).transpose()?;
    limits.method(choice).map_err(|e| parameter(e.to_string()))
}

/// A method by its name.
///
/// # Errors
/// `ParameterError` naming `method` for a name vdamp does not have.
pub fn method_name(py: Python<'_>, name: &str) -> PyResult<MethodName> {
    name.parse().map_err(|_| {
        let message = LimitsError::UnknownMethod(name.into()).to_string();
        crate::errors::parameter_named(py, message, "method", name)
    })
}

/// The limits file from `None` (the compiled-in defaults), a mapping, or the path of a limits JSON file.
///
/// # Errors
/// `ParameterError` for an invalid file or mapping, `OSError` for an unreadable file.
pub fn limits(value: Option<&Bound<'_, PyAny>>) -> PyResult<LimitsFile> {
    limits_with_source(value).map(|(file, _)| file)
}

/// As [`limits`], with where they come from as `vdamp validate` names it (`built-in (...)`, the path, or
/// `limits` for a mapping).
///
/// # Errors
/// As [`limits`].
pub fn limits_with_source(value: Option<&Bound<'_, PyAny>>) -> PyResult<(LimitsFile, String)> {
    let (text, source) = match value {
        None => (DEFAULT_LIMITS.to_string(), DEFAULT_LIMITS_SOURCE.to_string()),
        Some(v) if v.cast::<PyMapping>().is_ok() => (crate::convert::json_text(v)?, "limits".to_string()),
        Some(v) => {
            let path: PathBuf = v.extract().map_err(|_| parameter("`limits` must be a mapping or a path"))?;
            match path.to_str().and_then(vdamp_core::judge::builtin_limits) {
                Some(Ok((text, source))) => (text.to_string(), source.to_string()),
                Some(Err(message)) => return Err(parameter(message)),
                None => {
                    let text = vdamp_core::log::read_text_file(&path)
                        .map_err(|e| crate::errors::os_error(&e, &path.display().to_string()))?;
                    (text, path.display().to_string())
                }
            }
        }
    };
    Ok((parse_limits(&text, &source)?, source))
}

/// The criterion settings for a box on `box_side` (`"left"` or `"right"`, as the CLI's `--box-side`).
///
/// # Errors
/// `ParameterError` for another side.
pub fn criterion_config(py: Python<'_>, box_side: &str) -> PyResult<CriterionConfig> {
    let right = match box_side {
        "left" => false,
        "right" => true,
        other => {
            return Err(crate::errors::parameter_named(
                py,
                format!("box_side {other:?}: must be \"left\" or \"right\""),
                "box_side",
                other,
            ))
        }
    };
    Ok(CriterionConfig::default().with_box_on_the_right(right))
}

/// The check path with `method`, the criterion settings `cfg` and a wheelbase override.
pub fn judge_path(limits: &LimitsFile, method: Method, cfg: CriterionConfig, wheelbase: Option<f64>) -> Judge {
    Judge::new(limits.limits(), method, cfg, wheelbase)
}

/// One axle's result: the core's [`AxleResult`], read through getters of the same names (`passed` for its
/// `pass`, a Python keyword).
#[pyclass(module = "vdamp", name = "AxleResult", frozen)]
#[derive(Clone, Copy)]
pub struct PyAxleResult(pub AxleResult);

impl From<AxleResult> for PyAxleResult {
    fn from(a: AxleResult) -> Self {
        Self(a)
    }
}

/// The getters of [`PyAxleResult`], one per field of [`AxleResult`], and its methods.
macro_rules! axle_result_methods {
    ($($field:ident: $ty:ty),* $(,)?) => {
        #[pymethods]
        impl PyAxleResult {
            $(
                #[getter]
                fn $field(&self) -> $ty {
                    self.0.$field
                }
            )*

            /// `k <= limit`, or the combined method's score at most 0 (JSON key `pass`).
            #[getter]
            fn passed(&self) -> bool {
                self.0.pass
            }

            /// The CLI's JSON object of the axle.
            #[pyo3(name = "to_dict")]
            fn dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
                crate::convert::to_python(py, &self.0)
            }

            fn __repr__(&self) -> String {
                format!(
                    "AxleResult(k={:.1}, limit={:.1}, passed={})",
                    self.0.k,
                    self.0.limit,
                    if self.0.pass { "True" } else { "False" }
                )
            }
        }
    };
}

axle_result_methods!(
    k: f64,
    limit: f64,
    excitation_esd_max: f64,
    excitation_peak_hz: f64,
    oscillation_esd_max: f64,
    oscillation_peak_hz: f64,
    pitch_decay: f64,
    heave_decay: f64,
    end_free_ratio: f64,
    end_late_ratio: f64,
    end_damping: f64,
    end_frequency_hz: f64,
    end_swing_ratios: [f64; 3],
    end_drop_ratio: f64,
    end_rebound_ratio: f64,
    end_rebound_s: f64,
    roll_ratio: f64,
    roll_peak_rad_s: f64,
    roll_coupling: f64,
    roll_heave_coupling: f64,
    roll_climb_rad: f64,
    roll_climb_peak_rad_s: f64,
    score: Option<f64>,
    damping_left: Option<[f64; 3]>,
    left_worn_probability: Option<f64>,
);

/// The detected instants (s) and the four ranges as `(start_s, end_s)`.
#[pyclass(module = "vdamp", name = "Instants", frozen, get_all)]
#[derive(Clone, Copy)]
pub struct PyInstants {
    /// Front axle reaches the bump, s.
    pub front_axle_s: f64,
    /// Rear axle reaches the bump, s.
    pub rear_axle_s: f64,
    /// Front excitation range.
    pub front_excitation: (f64, f64),
    /// Front oscillation range.
    pub front_oscillation: (f64, f64),
    /// Rear excitation range.
    pub rear_excitation: (f64, f64),
    /// Rear oscillation range.
    pub rear_oscillation: (f64, f64),
}

impl From<Instants> for PyInstants {
    fn from(i: Instants) -> Self {
        let r = |r: Range| (r.start_s, r.end_s);
        Self {
            front_axle_s: i.front_axle_s,
            rear_axle_s: i.rear_axle_s,
            front_excitation: r(i.front_excitation),
            front_oscillation: r(i.front_oscillation),
            rear_excitation: r(i.rear_excitation),
            rear_oscillation: r(i.rear_oscillation),
        }
    }
}

#[pymethods]
impl PyInstants {
    /// The four ranges in order: front excitation, front oscillation, rear excitation, rear oscillation.
    #[getter]
    fn ranges(&self) -> [(f64, f64); 4] {
        [self.front_excitation, self.front_oscillation, self.rear_excitation, self.rear_oscillation]
    }

    /// The CLI's JSON object of the instants.
    #[pyo3(name = "to_dict")]
    fn dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let range = |(start_s, end_s): (f64, f64)| Range { start_s, end_s };
        let instants = Instants {
            front_axle_s: self.front_axle_s,
            rear_axle_s: self.rear_axle_s,
            front_excitation: range(self.front_excitation),
            front_oscillation: range(self.front_oscillation),
            rear_excitation: range(self.rear_excitation),
            rear_oscillation: range(self.rear_oscillation),
        };
        crate::convert::to_python(py, &instants)
    }

    fn __repr__(&self) -> String {
        format!("Instants(front_axle_s={:.3}, rear_axle_s={:.3})", self.front_axle_s, self.rear_axle_s)
    }
}

/// A judged crossing with what a plot needs, built without the interpreter.
pub struct Judged {
    /// The core's evaluation.
    pub evaluation: Evaluation,
    /// Warnings, as the CLI lists them.
    pub warnings: Vec<String>,
    /// Time of each sample, s.
    pub t: Vec<f64>,
    /// Bias-free pitch rate, rad/s.
    pub pitch_rate: Vec<f64>,
    /// The four ranges' ESDs, row-major `4 × bins`.
    pub spectra: Vec<f64>,
    /// Frequency spacing of the spectra, Hz.
    pub bin_hz: f64,
    /// The samples judged, for the report.
    pub samples: Vec<Sample>,
}

impl Judged {
    /// Collects the evaluator's last spectra and pitch rate for `samples`.
    pub fn new(judged: &vdamp_core::judge::Judged, samples: &[Sample], evaluator: &Evaluator) -> Self {
        let evaluation = judged.evaluation;
        let warnings = vdamp_core::judge::owned(&judged.warnings);
        Self {
            evaluation,
            warnings,
            t: samples.iter().map(|s| s.t).collect(),
            pitch_rate: evaluator.last_pitch_rate(samples.len()).to_vec(),
            spectra: (0..4).flat_map(|i| evaluator.last_spectrum(i).iter().copied()).collect(),
            bin_hz: evaluator.bin_hz(),
            samples: samples.to_vec(),
        }
    }
}

/// What a result's inspection report needs beside its log (owned; shared by the results of one call).
#[derive(Debug)]
pub struct ReportSettings {
    method: MethodName,
    fleet: [Option<vdamp_core::sweep::limits::GroupPercentiles>; 2],
    limits_source: String,
    derivation: String,
    cfg: CriterionConfig,
}

impl ReportSettings {
    /// The settings of results judged by `method` with `limits` (from `source`) and `cfg`.
    pub fn new(limits: &LimitsFile, source: String, method: &Method, cfg: CriterionConfig) -> std::sync::Arc<Self> {
        std::sync::Arc::new(Self {
            method: method.kind(),
            fleet: limits.fleet_percentiles(method.kind()),
            limits_source: source,
            derivation: limits.derivation.clone(),
            cfg,
        })
    }
}

/// What judging one log gave.
pub type Outcome = Result<Judged, Failure>;

/// Judges a log in memory by the core's check path.
///
/// # Errors
/// [`Failure::Log`] without a wheelbase, [`Failure::Refusal`] when the criterion refuses.
pub fn judge(log: &Log, judge: &mut Judge) -> Outcome {
    match judge.judge(log) {
        Ok(judged) => Ok(Judged::new(&judged, &log.samples, judge.evaluator())),
        Err(Rejection::Log(e)) => Err(Failure::Log(e)),
        Err(Rejection::Refusal(r)) => Err(Failure::Refusal(r)),
    }
}

/// The result of judging one log.
#[pyclass(module = "vdamp", name = "CheckResult", frozen)]
pub struct PyCheckResult {
    file: Option<String>,
    method: &'static str,
    verdict: String,
    reason: Option<String>,
    warnings: Vec<String>,
    error: Option<Py<PyAny>>,
    evaluation: Option<Evaluation>,
    t: Option<Py<PyArray1<f64>>>,
    pitch_rate: Option<Py<PyArray1<f64>>>,
    spectra: Option<Py<PyArray2<f64>>>,
    frequencies: Option<Py<PyArray1<f64>>>,
    /// The samples and the pitch rate, for the report.
    evidence: Option<(Vec<Sample>, Vec<f64>)>,
    report: std::sync::Arc<ReportSettings>,
}

impl PyCheckResult {
    /// The result of an outcome; a refusal raises with `raise_on_refusal`.
    ///
    /// # Errors
    /// The refusal's exception when `raise_on_refusal`; a Python error if the arrays cannot be built.
    pub fn new(
        py: Python<'_>,
        file: Option<String>,
        method: &'static str,
        outcome: Outcome,
        raise_on_refusal: bool,
        report: std::sync::Arc<ReportSettings>,
    ) -> PyResult<Self> {
        match outcome {
            Ok(j) => {
                let bins = j.spectra.len() / 4;
                let rows: Vec<Vec<f64>> = j.spectra.chunks(bins.max(1)).map(<[f64]>::to_vec).collect();
                let spectra = PyArray2::from_vec2(py, &rows).map_err(|e| parameter(e.to_string()))?;
                Ok(Self {
                    file,
                    method,
                    verdict: j.evaluation.condition.name().to_string(),
                    reason: None,
                    warnings: j.warnings,
                    error: None,
                    evaluation: Some(j.evaluation),
                    t: Some(PyArray1::from_vec(py, j.t).unbind()),
                    pitch_rate: Some(PyArray1::from_slice(py, &j.pitch_rate).unbind()),
                    spectra: Some(spectra.unbind()),
                    frequencies: Some(PyArray1::from_iter(py, (0..bins).map(|k| k as f64 * j.bin_hz)).unbind()),
                    evidence: Some((j.samples, j.pitch_rate)),
                    report,
                })
            }
            Err(failure) => {
                let reason = failure.reason();
                let err = failure.into_pyerr(py, file.as_deref());
                if raise_on_refusal {
                    return Err(err);
                }
                Ok(Self {
                    file,
                    method,
                    verdict: "refused".to_string(),
                    reason: Some(reason),
                    warnings: Vec::new(),
                    error: Some(err.into_value(py).into_any()),
                    evaluation: None,
                    t: None,
                    pitch_rate: None,
                    spectra: None,
                    frequencies: None,
                    evidence: None,
                    report,
                })
            }
        }
    }
}

impl PyCheckResult {
    /// What `vdamp check` reports for this log.
    fn record(&self) -> Record {
        match &self.evaluation {
            Some(e) => {
                let mut record = Record::judged(self.file.clone(), e, &[]);
                record.warnings.clone_from(&self.warnings);
                record
            }
            None => Record::refused(self.file.clone(), self.reason.clone().unwrap_or_default()),
        }
    }
}

#[pymethods]
impl PyCheckResult {
    /// The log's path as given (None for a log without a file).
    #[getter]
    fn file(&self) -> Option<String> {
        self.file.clone()
    }

    /// The method the verdict comes from: `combined` or `paper_esd`.
    #[getter]
    fn method(&self) -> &'static str {
        self.method
    }

    /// `intact`, `front_degraded`, `rear_degraded`, `both_degraded` or `refused`.
    #[getter]
    fn verdict(&self) -> String {
        self.verdict.clone()
    }

    /// Why the log was refused.
    #[getter]
    fn reason(&self) -> Option<String> {
        self.reason.clone()
    }

    /// Warnings about a judged crossing.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// The exception describing a refusal (`LogFormatError`, `RefusedCrossing` or `OSError`).
    #[getter]
    fn error(&self, py: Python<'_>) -> Option<Py<PyAny>> {
        self.error.as_ref().map(|e| e.clone_ref(py))
    }

    /// Whether the log was refused.
    #[getter]
    fn refused(&self) -> bool {
        self.evaluation.is_none()
    }

    /// Whether both axles pass.
    #[getter]
    fn passed(&self) -> bool {
        self.verdict == "intact"
    }

    /// Speed, km/h.
    #[getter]
    fn speed_kmh(&self) -> Option<f64> {
        self.evaluation.map(|e| e.speed_mps * 3.6)
    }

    /// Front axle.
    #[getter]
    fn front(&self) -> Option<PyAxleResult> {
        self.evaluation.map(|e| e.front.into())
    }

    /// Rear axle.
    #[getter]
    fn rear(&self) -> Option<PyAxleResult> {
        self.evaluation.map(|e| e.rear.into())
    }

    /// The four corners' verdicts as the CLI's JSON `corners` object: `{"fl": {"state", "score",
    /// "threshold", "worn_probability"}, "fr": …, "rl": …, "rr": …}` (None for a refused log).
    #[getter]
    fn corners<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.evaluation.map(|e| crate::convert::to_python(py, &e.corners())).transpose()
    }

    /// Detected instants and ranges.
    #[getter]
    fn instants(&self) -> Option<PyInstants> {
        self.evaluation.map(|e| e.instants.into())
    }

    /// Gyro bias removed, rad/s.
    #[getter]
    fn gyro_bias_rad_s(&self) -> Option<f64> {
        self.evaluation.map(|e| e.gyro_bias_rad_s)
    }

    /// Pitch-rate noise of the approach, rad/s.
    #[getter]
    fn noise_rad_s(&self) -> Option<f64> {
        self.evaluation.map(|e| e.noise_rad_s)
    }

    /// ln of the floor's band energies, (m/s²)²·s, shape `(9, 6)`: windows (front excitation, front free,
    /// rear excitation, rear free, rear late at the box, then front excitation and front free at the body's
    /// front end, front free at its rear end and rear free at its front end) × octave bands 0.3–1, 1–2, 2–4,
    /// 4–8, 8–16, 16–30 Hz; NaN without `az`.
    #[getter]
    fn floor_band_energies(&self, py: Python<'_>) -> PyResult<Option<Py<PyArray2<f64>>>> {
        self.evaluation
            .map(|e| {
                let rows: Vec<Vec<f64>> = e.floor_band_energies.iter().map(|w| w.to_vec()).collect();
                PyArray2::from_vec2(py, &rows).map(Bound::unbind).map_err(|e| parameter(e.to_string()))
            })
            .transpose()
    }

    /// Time of each judged sample, s.
    #[getter]
    fn t(&self, py: Python<'_>) -> Option<Py<PyArray1<f64>>> {
        self.t.as_ref().map(|a| a.clone_ref(py))
    }

    /// The bias-free pitch rate the criterion judged, rad/s.
    #[getter]
    fn pitch_rate(&self, py: Python<'_>) -> Option<Py<PyArray1<f64>>> {
        self.pitch_rate.as_ref().map(|a| a.clone_ref(py))
    }

    /// ESDs `|Δt·X(f)|²` of the four ranges, shape `(4, bins)`, rows in the order of `Instants.ranges`.
    #[getter]
    fn spectra(&self, py: Python<'_>) -> Option<Py<PyArray2<f64>>> {
        self.spectra.as_ref().map(|a| a.clone_ref(py))
    }

    /// Frequency of each spectrum bin, Hz.
    #[getter]
    fn frequencies(&self, py: Python<'_>) -> Option<Py<PyArray1<f64>>> {
        self.frequencies.as_ref().map(|a| a.clone_ref(py))
    }

    /// The CLI's per-file JSON object (`vdamp check --format json`, schema `vdamp-check-2`).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        crate::convert::to_python(py, &self.record())
    }

    /// The inspection report of `vdamp check --report`: one self-contained HTML page that prints on one A4
    /// sheet (the verdict, each axle's deciding value on the fleet's scale, the evidence, the method).
    fn to_html(&self, py: Python<'_>) -> String {
        let record = self.record();
        let r = &self.report;
        py.detach(|| {
            let ctx = vdamp_core::report::Context {
                method: r.method,
                fleet: r.fleet,
                limits_source: &r.limits_source,
                derivation: &r.derivation,
                cfg: r.cfg,
            };
            let series =
                self.evidence.as_ref().map(|(samples, pitch_rate)| vdamp_core::report::Series { samples, pitch_rate });
            vdamp_core::report::html(&record, series.as_ref(), &ctx)
        })
    }

    fn __repr__(&self) -> String {
        let file = self.file.as_deref().map(|f| format!("{f:?}, ")).unwrap_or_default();
        match (&self.evaluation, &self.reason) {
            (Some(e), _) => format!(
                "CheckResult({file}verdict={:?}, speed_kmh={:.1}, front_k={:.1}, rear_k={:.1})",
                self.verdict,
                e.speed_mps * 3.6,
                e.front.k,
                e.rear.k
            ),
            (None, reason) => {
                format!("CheckResult({file}verdict=\"refused\", reason={:?})", reason.as_deref().unwrap_or(""))
            }
        }
    }
}

/// One log to judge: a file, or a `Log` object's copy.
enum Input {
    Path(PathBuf),
    Log(Box<Log>, Option<String>),
}

impl Input {
    fn from_object(item: &Bound<'_, PyAny>) -> PyResult<Self> {
        if let Ok(log) = item.cast::<PyLog>() {
            let log = log.get();
            return Ok(Input::Log(Box::new(log.log.clone()), log.path.clone()));
        }
        item.extract::<PathBuf>()
            .map(Input::Path)
            .map_err(|_| parameter(format!("expected a path or a vdamp.Log, not {}", item.get_type())))
    }
}

/// Judges one log (a path or a `Log`) or a sequence of them.
#[pyfunction]
#[pyo3(signature = (
    logs, *, wheelbase_m = None, limits = None, method = None, raise_on_refusal = false, columns = None,
    gyro_unit = "rad/s", accel_unit = "m/s2", time_unit = "s", delimiter = ",", box_side = "left", wheelbase = None
))]
#[allow(clippy::too_many_arguments)]
fn check(
    py: Python<'_>,
    logs: &Bound<'_, PyAny>,
    wheelbase_m: Option<f64>,
    limits: Option<&Bound<'_, PyAny>>,
    method: Option<&str>,
    raise_on_refusal: bool,
    columns: Option<&Bound<'_, PyAny>>,
    gyro_unit: &str,
    accel_unit: &str,
    time_unit: &str,
    delimiter: &str,
    box_side: &str,
    wheelbase: Option<f64>,
) -> PyResult<Py<PyAny>> {
    let (limits, source) = self::limits_with_source(limits)?;
    let cfg = criterion_config(py, box_side)?;
    let method = judging_method(py, &limits, method)?;
    let report = ReportSettings::new(&limits, source, &method, cfg);
    let wheelbase = match (wheelbase_m, wheelbase) {
        (Some(_), Some(_)) => {
            return Err(parameter("give `wheelbase_m` only: `wheelbase` is its deprecated name"));
        }
        (None, Some(l)) => {
            PyErr::warn(
                py,
                &py.get_type::<pyo3::exceptions::PyDeprecationWarning>(),
                c"check(wheelbase=...) is deprecated: use wheelbase_m=...",
                1,
            )?;
            Some(l)
        }
        (given, None) => given,
    };
    if let Some(l) = wheelbase {
        vdamp_core::judge::check_wheelbase_override(l)
            .map_err(|e| crate::errors::parameter_named(py, format!("wheelbase_m {e}"), "wheelbase_m", l))?;
    }
    let opts = read_options(py, &Layout { columns, gyro_unit, accel_unit, time_unit, delimiter })?;
    let single = logs.cast::<PyLog>().is_ok() || logs.extract::<PathBuf>().is_ok();
    let inputs: Vec<Input> = if single {
        vec![Input::from_object(logs)?]
    } else {
        logs.try_iter()
            .map_err(|_| parameter("`logs` must be a path, a vdamp.Log or a sequence of them"))?
            .map(|item| Input::from_object(&item?))
            .collect::<PyResult<_>>()?
    };
    let outcomes: Vec<(Option<String>, Outcome)> = py.detach(|| {
        let mut path_judge = judge_path(&limits, method.clone(), cfg, wheelbase);
        inputs
            .into_iter()
            .map(|input| match input {
                Input::Path(path) => {
                    let outcome = read_file(&path, &opts).and_then(|log| judge(&log, &mut path_judge));
                    (Some(path.display().to_string()), outcome)
                }
                Input::Log(log, file) => (file, judge(&log, &mut path_judge)),
            })
            .collect()
    });
    let mut results = Vec::with_capacity(outcomes.len());
    for (file, outcome) in outcomes {
        results.push(PyCheckResult::new(py, file, method.name(), outcome, raise_on_refusal, report.clone())?);
    }
    if single {
        let result = results.pop().ok_or_else(|| parameter("no log"))?;
        return Ok(Bound::new(py, result)?.into_any().unbind());
    }
    Ok(PyList::new(py, results)?.into_any().unbind())
}

/// The verdict on one car from two or more of its crossings' results (`vdamp check --same-car`): per axle the
/// mean of their combined-method scores against 0, the damping estimate of the sweep's same-car pairs, and
/// the corners; `limits` must be those the results were judged with.
#[pyfunction]
#[pyo3(signature = (results, *, limits = None))]
#[allow(clippy::needless_pass_by_value)] // pyo3 passes extracted arguments by value
fn same_car<'py>(
    py: Python<'py>,
    results: Vec<PyRef<'py, PyCheckResult>>,
    limits: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let limits = self::limits(limits)?;
    let Method::Combined(model) = judging_method(py, &limits, Some("combined"))? else {
        return Err(parameter("same_car needs the combined method's model"));
    };
    let mut evaluations = Vec::with_capacity(results.len());
    for (i, r) in results.iter().enumerate() {
        let e = r.evaluation.ok_or_else(|| parameter(format!("results[{i}] was refused: no same-car verdict")))?;
        evaluations.push(e);
    }
    let car = vdamp_core::judge::same_car(&evaluations, &model)
        .ok_or_else(|| parameter("same_car needs two or more results, each judged by the combined method (with az)"))?;
    crate::convert::to_python(py, &car)
}

/// Adds the result classes, `check`, `same_car` and `DEFAULT_LIMITS`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<PyAxleResult>()?;
    m.add_class::<PyInstants>()?;
    m.add_class::<PyCheckResult>()?;
    m.add_function(wrap_pyfunction!(check, m)?)?;
    m.add_function(wrap_pyfunction!(same_car, m)?)?;
    m.add("DEFAULT_LIMITS", crate::convert::from_json(py, DEFAULT_LIMITS)?)?;
    Ok(())
}
