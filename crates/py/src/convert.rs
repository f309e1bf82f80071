//! Conversions between Python objects and plain Rust values shared by the modules: array-likes to `Vec<f64>`,
//! and the JSON bridge for parameter structs (a Python dict goes through `json.dumps` into serde).

use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyString;

use crate::errors::parameter;

/// Any 1-D array-like of numbers as `Vec<f64>` (numpy converts lists, tuples and other dtypes).
pub fn f64_vec(value: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let array = float_array(value, name)?;
    if array.ndim() != 1 {
        return Err(parameter(format!("`{name}` must be one-dimensional, not of shape {:?}", array.shape())));
    }
    let array: PyReadonlyArray1<'_, f64> =
        array.cast_into::<PyArray1<f64>>().map_err(|e| parameter(format!("`{name}`: {e}")))?.readonly();
    Ok(array.as_array().iter().copied().collect())
}

/// `numpy.asarray(value, dtype=float64)`.
pub fn float_array<'py>(value: &Bound<'py, PyAny>, name: &str) -> PyResult<Bound<'py, numpy::PyUntypedArray>> {
    let py = value.py();
    let numpy = py.import("numpy")?;
    let array = numpy
        .call_method1("asarray", (value, numpy.getattr("float64")?))
        .map_err(|e| parameter(format!("`{name}` must be an array of numbers: {e}")))?;
    array.cast_into::<numpy::PyUntypedArray>().map_err(|e| parameter(format!("`{name}`: {e}")))
}

/// A dict (or JSON text) as JSON text for serde.
pub fn json_text(value: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(text) = value.cast::<PyString>() {
        return Ok(text.to_cow()?.into_owned());
    }
    let json = value.py().import("json")?;
    json.call_method1("dumps", (value,))?.extract()
}

/// A serde value as a Python object (through `json.loads`).
pub fn from_json<'py>(py: Python<'py>, text: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("json")?.call_method1("loads", (text,))
}

/// A value as the Python object of its JSON (the CLI's bytes: non-finite numbers are `None`).
///
/// # Errors
/// A `ParameterError` if the value cannot be written as JSON.
pub fn to_python<'py, T: serde::Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| crate::errors::parameter(e.to_string()))?;
    from_json(py, &text)
}
