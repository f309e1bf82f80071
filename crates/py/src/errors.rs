//! The exception tree of `vdamp` and the mapping from the core's error types onto it.
//!
//! ```text
//! VdampError(Exception)          anything vdamp refuses (also: a simulation that diverged)
//! ├── LogFormatError             a log file that cannot be read: path, row, column, column_name, kind
//! ├── RefusedCrossing            a readable log that cannot be judged: path, reason, kind
//! └── ParameterError             an invalid argument, vehicle, scenario, limits or registry: name, value
//! ```
//!
//! The attributes are set on each raised instance; the classes carry `None` defaults so that an exception
//! raised by hand still has them. `kind` is the name of the core's enum variant (`NotANumber`, `Truncated`,
//! ...), for code that wants to tell the cases apart without parsing messages.

use pyo3::exceptions::{PyBaseException, PyException, PyOSError};
use pyo3::prelude::*;
use pyo3::types::PyType;
use vdamp_core::criterion::Refusal;
use vdamp_core::fleet::RegistryError;
use vdamp_core::{LogError, LogErrorKind};

pyo3::create_exception!(vdamp, VdampError, PyException, "Base class of everything vdamp refuses.");
pyo3::create_exception!(
    vdamp,
    LogFormatError,
    VdampError,
    "A log that cannot be read: `path`, `row` (1-based line, None for the file as a whole), `column` (1-based \
     cell), `column_name` (the header's name) and `kind` (the reason's name, e.g. `NotANumber`)."
);
pyo3::create_exception!(
    vdamp,
    RefusedCrossing,
    VdampError,
    "A readable log that cannot be judged: `reason` (the message without the path), `kind` (e.g. `Truncated`) \
     and `path`."
);
pyo3::create_exception!(
    vdamp,
    ParameterError,
    VdampError,
    "An invalid argument, vehicle, scenario, limit value or registry: `name` (the parameter, where one is at \
     fault) and `value`."
);

/// The instance attributes of each class, all defaulting to `None` on the class.
const ATTRIBUTES: [(&str, &[&str]); 3] = [
    ("LogFormatError", &["path", "row", "column", "column_name", "kind"]),
    ("RefusedCrossing", &["path", "reason", "kind"]),
    ("ParameterError", &["name", "value"]),
];

/// Adds the four classes to the module, with their attribute defaults.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("VdampError", py.get_type::<VdampError>())?;
    let classes: [Bound<'_, PyType>; 3] =
        [py.get_type::<LogFormatError>(), py.get_type::<RefusedCrossing>(), py.get_type::<ParameterError>()];
    for (class, (name, attributes)) in classes.into_iter().zip(ATTRIBUTES) {
        for attribute in attributes {
            class.setattr(*attribute, py.None())?;
        }
        m.add(name, class)?;
    }
    Ok(())
}

/// The name of an enum variant from its `Debug` text (`NotANumber { cell: .. }` → `NotANumber`).
fn variant_name(debug: &str) -> String {
    debug.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect()
}

/// `path: message`, or the message alone.
fn with_path(path: Option<&str>, message: &str) -> String {
    match path {
        Some(p) => format!("{p}: {message}"),
        None => message.to_string(),
    }
}

/// `err` with the attributes `set` puts on its instance; a failure to set one becomes the raised error.
fn with_attributes<'py>(
    py: Python<'py>,
    err: PyErr,
    set: impl FnOnce(&Bound<'py, PyBaseException>) -> PyResult<()>,
) -> PyErr {
    match set(err.value(py)) {
        Ok(()) => err,
        Err(e) => e,
    }
}

/// An `OSError` for a file that cannot be read: `OSError(errno, strerror, filename)`, which Python turns into
/// the subclass of the errno (`FileNotFoundError`, `PermissionError`, ...).
pub fn os_error(err: &std::io::Error, path: &str) -> PyErr {
    match err.raw_os_error() {
        Some(errno) => {
            let text = err.to_string();
            let strerror = text.strip_suffix(&format!(" (os error {errno})")).unwrap_or(&text).to_string();
            PyOSError::new_err((errno, strerror, path.to_string()))
        }
        None => PyOSError::new_err(format!("{path}: {err}")),
    }
}

/// A `ParameterError` with a message and no parameter name.
pub fn parameter(message: impl Into<String>) -> PyErr {
    ParameterError::new_err(message.into())
}

/// A `ParameterError` naming the parameter and its value.
pub fn parameter_named<'py, V: IntoPyObject<'py>>(py: Python<'py>, message: String, name: &str, value: V) -> PyErr {
    with_attributes(py, ParameterError::new_err(message), |e| {
        e.setattr("name", name)?;
        e.setattr("value", value)
    })
}

/// A count argument (`top`, `threads`, `n`, ...) taken as a Python int: a negative one is a `ParameterError`
/// naming it, as every invalid argument is, not the `OverflowError` of an unsigned conversion.
///
/// # Errors
/// `ParameterError` for a negative `value`.
pub fn count(py: Python<'_>, name: &str, value: i64) -> PyResult<usize> {
    usize::try_from(value)
        .map_err(|_| parameter_named(py, format!("{name} {value}: must not be negative"), name, value))
}

/// Maps a reader error: invalid options become `ParameterError`, everything else `LogFormatError`.
pub fn log_error(py: Python<'_>, err: &LogError, path: Option<&str>) -> PyErr {
    let message = with_path(path, &err.to_string());
    if let LogErrorKind::InvalidOption { option, value, .. } = &err.kind {
        return parameter_named(py, message, option, value.as_str());
    }
    with_attributes(py, LogFormatError::new_err(message), |e| {
        e.setattr("path", path)?;
        e.setattr("row", (err.row > 0).then_some(err.row))?;
        e.setattr("column", err.column)?;
        e.setattr("column_name", err.column_name.as_deref())?;
        e.setattr("kind", variant_name(&format!("{:?}", err.kind)))
    })
}

/// A `LogFormatError` for sample `index` (0-based) of a log built from arrays: `row` is the index,
/// `column_name` the array's name.
pub fn sample_error(py: Python<'_>, err: &LogError, index: usize) -> PyErr {
    let array = err.column_name.as_deref().map(|c| format!(" of `{c}`")).unwrap_or_default();
    with_attributes(py, LogFormatError::new_err(format!("sample {index}{array}: {}", err.kind)), |e| {
        e.setattr("row", index)?;
        e.setattr("column", err.column)?;
        e.setattr("column_name", err.column_name.as_deref())?;
        e.setattr("kind", variant_name(&format!("{:?}", err.kind)))
    })
}

/// A `LogFormatError` for a labels file (of a validation set) at `row`, `column`: `kind` `Labels` for a row
/// that does not parse, `MissingLog` for a listed log that is not there; the message names
/// `path:row:column` as the CLI's.
pub fn labels_error(py: Python<'_>, path: &str, row: usize, column: usize, message: &str, kind: &str) -> PyErr {
    with_attributes(py, LogFormatError::new_err(format!("{path}:{row}:{column}: {message}")), |e| {
        e.setattr("path", path)?;
        e.setattr("row", row)?;
        e.setattr("column", column)?;
        e.setattr("kind", kind)
    })
}

/// Maps a criterion refusal to `RefusedCrossing`.
pub fn refusal(py: Python<'_>, refusal: &Refusal, path: Option<&str>) -> PyErr {
    let reason = refusal.to_string();
    with_attributes(py, RefusedCrossing::new_err(with_path(path, &reason)), |e| {
        e.setattr("path", path)?;
        e.setattr("reason", reason.as_str())?;
        e.setattr("kind", variant_name(&format!("{refusal:?}")))
    })
}

/// Maps the core's error: parameters and equilibrium to `ParameterError`, logs to `LogFormatError`, the rest
/// (a diverged simulation) to `VdampError`.
pub fn core_error(py: Python<'_>, err: &vdamp_core::Error) -> PyErr {
    match err {
        vdamp_core::Error::InvalidParameter { name, value, .. } => parameter_named(py, err.to_string(), name, *value),
        vdamp_core::Error::NoEquilibrium(_) => parameter(err.to_string()),
        vdamp_core::Error::Log(e) => log_error(py, e, None),
        _ => VdampError::new_err(err.to_string()),
    }
}

/// Maps a refused registry to `ParameterError`, the message naming `file:row:column` as the CLI does.
pub fn registry_error(py: Python<'_>, err: &RegistryError, file: &str) -> PyErr {
    let message = match (err.row(), err.column()) {
        (Some(row), Some(column)) => format!("{file}:{row}:{column}: {err}"),
        (Some(row), None) => format!("{file}:{row}: {err}"),
        _ => format!("{file}: {err}"),
    };
    match err {
        RegistryError::InvalidValue { name, value, .. } => parameter_named(py, message, name, value.as_str()),
        _ => parameter(message),
    }
}

#[cfg(test)]
mod tests {
    use super::variant_name;

    #[test]
    fn variant_names_come_from_debug_text() {
        assert_eq!(variant_name("NotANumber { cell: \"abc\" }"), "NotANumber");
        assert_eq!(variant_name("NoCrossing"), "NoCrossing");
        assert_eq!(variant_name("TooFewRows { rows: 1 }"), "TooFewRows");
    }
}
