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

pub mod check;
mod convert;
pub mod errors;
pub mod fleet;
pub mod log;
pub mod simulate;
pub mod stream;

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
    // The sweep, validate and sensitivity bindings go here, one module each like the above, once the core
    // has them.
    Ok(())
}
