//! `vdamp.read_log` and the `Log` class: a `vdamp-log-1` log (or another logger's CSV through a column
//! mapping and units) as numpy arrays and metadata.
//!
//! A `Log` is immutable: each array attribute is a fresh numpy copy of the samples the core judges, so that
//! changing an array cannot make `check(log)` judge something else than what the log holds.

use std::path::Path;

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyMapping, PyString};
use vdamp_core::criterion::Refusal;
use vdamp_core::log::{read, AccelUnit, GyroUnit, ReadOptions, TimeUnit, CHANNELS};
use vdamp_core::{Log, LogError, Sample};

use crate::errors::{log_error, os_error, parameter, refusal};

/// A log in memory: 100 Hz samples (resampled by the reader where the file had another rate) and metadata.
#[pyclass(module = "vdamp", name = "Log", frozen)]
pub struct PyLog {
    /// The core's log.
    pub log: Log,
    /// The file it was read from, if any.
    pub path: Option<String>,
}

impl PyLog {
    fn column(&self, py: Python<'_>, index: usize, value: fn(&Sample) -> f64) -> Option<Py<PyArray1<f64>>> {
        self.log.present[index].then(|| PyArray1::from_iter(py, self.log.samples.iter().map(value)).unbind())
    }
}

/// The text `Log.from_arrays` reads: the arrays as a `vdamp-log-1` file (only the header's keys given), each
/// value in Rust's shortest form that reads back to the same number. The first sample is on line `3 +` the
/// number of metadata lines.
fn log_text(columns: &[(&str, Vec<f64>)], wheelbase_m: Option<f64>, vehicle: Option<&str>) -> (String, usize) {
    use std::fmt::Write as _;
    let mut text = String::from("# format: vdamp-log-1\n");
    if let Some(l) = wheelbase_m {
        let _ = writeln!(text, "# wheelbase_m: {l}");
    }
    if let Some(v) = vehicle {
        let _ = writeln!(text, "# vehicle: {}", v.replace(['\n', '\r'], " "));
    }
    let first_row = text.lines().count() + 2;
    text.push_str(&columns.iter().map(|(name, _)| *name).collect::<Vec<_>>().join(","));
    text.push('\n');
    for i in 0..columns.first().map_or(0, |(_, v)| v.len()) {
        for (k, (_, values)) in columns.iter().enumerate() {
            let _ = write!(text, "{}{}", if k == 0 { "" } else { "," }, values[i]);
        }
        text.push('\n');
    }
    (text, first_row)
}

#[pymethods]
impl PyLog {
    /// A log of one's own arrays (time in s, specific force in m/s², rates in rad/s, ISO 8855 body axes), read
    /// by the same rules as a file: the channels left out are absent, a rate other than 100 Hz is resampled,
    /// and a sample the reader refuses raises `LogFormatError` with `row` the sample's 0-based index and
    /// `column_name` the array's name.
    #[staticmethod]
    #[pyo3(signature = (t, ax = None, ay = None, az = None, wx = None, wy = None, wz = None, *, wheelbase_m = None, vehicle = None))]
    #[allow(clippy::too_many_arguments)]
    fn from_arrays(
        py: Python<'_>,
        t: &Bound<'_, PyAny>,
        ax: Option<&Bound<'_, PyAny>>,
        ay: Option<&Bound<'_, PyAny>>,
        az: Option<&Bound<'_, PyAny>>,
        wx: Option<&Bound<'_, PyAny>>,
        wy: Option<&Bound<'_, PyAny>>,
        wz: Option<&Bound<'_, PyAny>>,
        wheelbase_m: Option<f64>,
        vehicle: Option<&str>,
    ) -> PyResult<Self> {
        let wy = wy.ok_or_else(|| parameter("`wy` is required: the pitch rate, rad/s"))?;
        let mut columns = vec![("t", crate::convert::f64_vec(t, "t")?)];
        for (name, array) in [("ax", ax), ("ay", ay), ("az", az), ("wx", wx), ("wy", Some(wy)), ("wz", wz)] {
            if let Some(a) = array {
                let values = crate::convert::f64_vec(a, name)?;
                if values.len() != columns[0].1.len() {
                    return Err(crate::errors::parameter_named(
                        py,
                        format!("`{name}` has {} values, `t` {}", values.len(), columns[0].1.len()),
                        name,
                        values.len(),
                    ));
                }
                columns.push((name, values));
            }
        }
        if let Some(l) = wheelbase_m {
            vdamp_core::judge::check_wheelbase_override(l)
                .map_err(|e| crate::errors::parameter_named(py, format!("wheelbase_m {e}"), "wheelbase_m", l))?;
        }
        let (text, first_row) = log_text(&columns, wheelbase_m, vehicle);
        let read = py.detach(|| read(text.as_bytes(), &ReadOptions::default()));
        let log = read.map_err(|e| {
            if e.row >= first_row {
                crate::errors::sample_error(py, &e, e.row - first_row)
            } else {
                log_error(py, &e, None)
            }
        })?;
        Ok(Self { log, path: None })
    }

    /// Time, s.
    #[getter]
    fn t(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        PyArray1::from_iter(py, self.log.samples.iter().map(|s| s.t)).unbind()
    }

    /// Specific force forward, m/s² (None if the file has no such column).
    #[getter]
    fn ax(&self, py: Python<'_>) -> Option<Py<PyArray1<f64>>> {
        self.column(py, 0, |s| s.ax)
    }

    /// Specific force left, m/s².
    #[getter]
    fn ay(&self, py: Python<'_>) -> Option<Py<PyArray1<f64>>> {
        self.column(py, 1, |s| s.ay)
    }

    /// Specific force up, m/s² (≈ +9.81 at rest).
    #[getter]
    fn az(&self, py: Python<'_>) -> Option<Py<PyArray1<f64>>> {
        self.column(py, 2, |s| s.az)
    }

    /// Roll rate, rad/s.
    #[getter]
    fn wx(&self, py: Python<'_>) -> Option<Py<PyArray1<f64>>> {
        self.column(py, 3, |s| s.wx)
    }

    /// Pitch rate, rad/s (positive = nose down); every log has it.
    #[getter]
    fn wy(&self, py: Python<'_>) -> Py<PyArray1<f64>> {
        PyArray1::from_iter(py, self.log.samples.iter().map(|s| s.wy)).unbind()
    }

    /// Yaw rate, rad/s.
    #[getter]
    fn wz(&self, py: Python<'_>) -> Option<Py<PyArray1<f64>>> {
        self.column(py, 5, |s| s.wz)
    }

    /// Vehicle speed, m/s, where the file has a `speed` column.
    #[getter]
    fn speed(&self, py: Python<'_>) -> Option<Py<PyArray1<f64>>> {
        self.log.speed_mps.as_deref().map(|v| PyArray1::from_slice(py, v).unbind())
    }

    /// The channels the log has, of `ax ay az wx wy wz`.
    #[getter]
    fn channels(&self) -> Vec<&'static str> {
        CHANNELS.iter().zip(self.log.present).filter_map(|(name, present)| present.then_some(*name)).collect()
    }

    /// `# wheelbase_m`, m.
    #[getter]
    fn wheelbase_m(&self) -> Option<f64> {
        self.log.meta.wheelbase_m
    }

    /// `# sample_rate_hz` (100 after resampling).
    #[getter]
    fn sample_rate_hz(&self) -> Option<f64> {
        self.log.meta.sample_rate_hz
    }

    /// `# vehicle`.
    #[getter]
    fn vehicle(&self) -> Option<String> {
        self.log.meta.vehicle.clone()
    }

    /// `# format`.
    #[getter]
    fn format(&self) -> Option<String> {
        self.log.meta.format.clone()
    }

    /// Every other `# key: value` of the header, in file order.
    #[getter]
    fn meta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let dict = PyDict::new(py);
        for (k, v) in &self.log.meta.extra {
            dict.set_item(k, v)?;
        }
        Ok(dict)
    }

    /// The file the log was read from (None for a simulated log).
    #[getter]
    fn path(&self) -> Option<String> {
        self.path.clone()
    }

    /// The log as `vdamp-log-1` CSV text.
    fn to_csv(&self) -> String {
        self.log.to_csv()
    }

    fn __len__(&self) -> usize {
        self.log.samples.len()
    }

    fn __repr__(&self) -> String {
        let duration = match (self.log.samples.first(), self.log.samples.last()) {
            (Some(a), Some(b)) => b.t - a.t,
            _ => 0.0,
        };
        format!(
            "Log({} samples, {duration:.2} s, wheelbase_m={}, vehicle={:?}{})",
            self.log.samples.len(),
            self.log.meta.wheelbase_m.map_or_else(|| "None".to_string(), |l| l.to_string()),
            self.log.meta.vehicle.as_deref().unwrap_or(""),
            self.path.as_deref().map(|p| format!(", path={p:?}")).unwrap_or_default()
        )
    }
}

/// Why a log was not judged, before it becomes a Python exception (built without the interpreter).
#[derive(Debug)]
pub enum Failure {
    /// The file cannot be read.
    Io(std::io::Error),
    /// The reader refused the file (or it gives no wheelbase).
    Log(LogError),
    /// The criterion refused the crossing.
    Refusal(Refusal),
}

impl Failure {
    /// The reason as the CLI's `vdamp check --format json` gives it (without the file name).
    pub fn reason(&self) -> String {
        match self {
            Failure::Io(e) => format!("cannot read: {e}"),
            Failure::Log(e) => e.to_string(),
            Failure::Refusal(r) => r.to_string(),
        }
    }

    /// The exception: `OSError` (with `filename`), `LogFormatError` or `RefusedCrossing`.
    pub fn into_pyerr(self, py: Python<'_>, path: Option<&str>) -> PyErr {
        match self {
            Failure::Io(e) => os_error(&e, path.unwrap_or("")),
            Failure::Log(e) => log_error(py, &e, path),
            Failure::Refusal(r) => refusal(py, &r, path),
        }
    }
}

/// Reads a log file (size checked before reading it whole).
///
/// # Errors
/// [`Failure::Io`] or [`Failure::Log`].
pub fn read_file(path: &Path, opts: &ReadOptions) -> Result<Log, Failure> {
    let len = std::fs::metadata(path).map_err(Failure::Io)?.len();
    vdamp_core::judge::check_size(len, opts).map_err(Failure::Log)?;
    let bytes = std::fs::File::open(path).and_then(|f| vdamp_core::log::read_bounded(f, opts.max_bytes)).map_err(
        |e| match e.kind() {
            // Past the limit only in the reading (a pipe, a growing file): the size check's refusal.
            std::io::ErrorKind::FileTooLarge => match vdamp_core::judge::check_size(opts.max_bytes as u64 + 1, opts) {
                Err(e) => Failure::Log(e),
                Ok(()) => Failure::Io(e),
            },
            _ => Failure::Io(e),
        },
    )?;
    read(&bytes, opts).map_err(Failure::Log)
}

/// The reader's keyword arguments: `columns` as the CLI's `t=time,wy=gyro_y` text or a mapping
/// `{"wy": "gyro_y"}` (our name to the file's header name), the units and the delimiter, as the CLI spells them.
pub struct Layout<'a, 'py> {
    /// `columns=`.
    pub columns: Option<&'a Bound<'py, PyAny>>,
    /// `gyro_unit=`.
    pub gyro_unit: &'a str,
    /// `accel_unit=`.
    pub accel_unit: &'a str,
    /// `time_unit=`.
    pub time_unit: &'a str,
    /// `delimiter=`.
    pub delimiter: &'a str,
}

/// Reader options from the keyword arguments.
///
/// # Errors
/// `ParameterError` for an invalid mapping, unit or delimiter.
pub fn read_options(py: Python<'_>, layout: &Layout<'_, '_>) -> PyResult<ReadOptions> {
    let Layout { columns, gyro_unit, accel_unit, time_unit, delimiter } = *layout;
    let mut opts = ReadOptions::default();
    if let Some(columns) = columns {
        let spec = if let Ok(text) = columns.cast::<PyString>() {
            text.to_cow()?.into_owned()
        } else {
            let mapping = columns.cast::<PyMapping>().map_err(|_| {
                parameter("`columns` must be a text `t=time,wy=gyro_y` or a mapping {\"wy\": \"gyro_y\"}")
            })?;
            let mut items = Vec::new();
            for item in mapping.items()?.iter() {
                let (ours, theirs): (String, String) = item.extract()?;
                items.push(format!("{ours}={theirs}"));
            }
            items.join(",")
        };
        opts.columns = ReadOptions::parse_columns(&spec).map_err(|e| log_error(py, &e, None))?;
    }
    opts.gyro_unit = gyro_unit.parse::<GyroUnit>().map_err(|e| log_error(py, &e, None))?;
    opts.accel_unit = accel_unit.parse::<AccelUnit>().map_err(|e| log_error(py, &e, None))?;
    opts.time_unit = time_unit.parse::<TimeUnit>().map_err(|e| log_error(py, &e, None))?;
    opts.delimiter = ReadOptions::parse_delimiter(delimiter).map_err(|e| log_error(py, &e, None))?;
    Ok(opts)
}

/// Reads a log file.
#[pyfunction]
#[pyo3(signature = (
    path, *, columns = None, gyro_unit = "rad/s", accel_unit = "m/s2", time_unit = "s", delimiter = ","
))]
#[allow(clippy::needless_pass_by_value)] // pyo3 passes extracted arguments by value
fn read_log(
    py: Python<'_>,
    path: std::path::PathBuf,
    columns: Option<&Bound<'_, PyAny>>,
    gyro_unit: &str,
    accel_unit: &str,
    time_unit: &str,
    delimiter: &str,
) -> PyResult<PyLog> {
    let opts = read_options(py, &Layout { columns, gyro_unit, accel_unit, time_unit, delimiter })?;
    let name = path.display().to_string();
    let log = py.detach(|| read_file(&path, &opts)).map_err(|f| f.into_pyerr(py, Some(&name)))?;
    Ok(PyLog { log, path: Some(name) })
}

/// Adds `Log` and `read_log`.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyLog>()?;
    m.add_function(wrap_pyfunction!(read_log, m)?)?;
    Ok(())
}
