//! # vdamp-py
//!
//! The Python module `vdamp._vdamp`, packed with the pure-Python part of `python/vdamp` into the `vdamp` wheel
//! by maturin (`pip install .` at the repository root). It is thin: it converts between numpy arrays and the
//! core's types, calls [`vdamp_core`] the way the CLI does, and maps the core's errors onto the exception tree
//! of [`errors`]. Long work (simulating, judging many logs) runs with the interpreter detached, so other
//! Python threads go on meanwhile.
//!
//! The typed interface is the hand-written `python/vdamp/_vdamp.pyi`, checked against this module by
//! `python -m mypy.stubtest vdamp._vdamp`.
//!
//! Adding a binding: a module here with a
//! `register(m)` called from [`vdamp_module`], core errors mapped through [`errors`], long work inside
//! `py.detach`; its classes and functions in `_vdamp.pyi` (with `__all__`), re-exported by
//! `python/vdamp/__init__.py`, and a test in `python/tests` against the CLI.

pub mod check;
mod convert;
pub mod errors;
pub mod fleet;
pub mod log;
pub mod sensitivity;
pub mod simulate;
pub mod stream;
pub mod sweep;
pub mod validate;

use pyo3::prelude::*;

/// The module `vdamp._vdamp`.
///
/// # Errors
/// A Python error if a member cannot be added (only on interpreter failure).
#[pymodule(name = "_vdamp")]
pub fn vdamp_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    errors::register(m)?;
    log::register(m)?;
    check::register(m)?;
    stream::register(m)?;
    simulate::register(m)?;
    fleet::register(m)?;
    sweep::register(m)?;
    validate::register(m)?;
    sensitivity::register(m)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use pyo3::prelude::*;
    use pyo3::types::PyDict;

    /// `cargo test` links libpython (no `extension-module` feature) and runs the module in an embedded
    /// interpreter: the exception tree and a refused crossing.
    #[test]
    fn module_runs_in_an_embedded_interpreter() {
        Python::initialize();
        Python::attach(|py| -> PyResult<()> {
            let m = PyModule::new(py, "_vdamp")?;
            super::vdamp_module(&m)?;
            let globals = PyDict::new(py);
            globals.set_item("m", &m)?;
            globals.set_item("root", concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))?;
            py.run(
                cr#"
assert issubclass(m.RefusedCrossing, m.VdampError) and issubclass(m.LogFormatError, m.VdampError)
r = m.check(root + "/fixtures/bad/truncated.csv")
assert r.verdict == "refused" and r.error.kind == "Truncated", r
try:
    m.read_log(root + "/fixtures/bad/non_numeric.csv")
except m.LogFormatError as e:
    assert (e.row, e.column, e.column_name, e.kind) == (8, 4, "az", "NotANumber"), e
else:
    raise AssertionError("no LogFormatError")
"#,
                Some(&globals),
                None,
            )
        })
        .expect("the module works in an embedded interpreter");
    }
}
