//! The core's error type.
//!
//! One `#[non_exhaustive]` enum for everything the engine can refuse: bad parameters, a simulation that
//! cannot start or diverges, a log that cannot be read, a crossing that cannot be judged. Front ends (CLI,
//! Python) add file names and map the variants to exit codes and exception classes.

use alloc::string::String;

/// Everything `vdamp-core` can refuse.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A vehicle, scenario or sensor parameter is out of its physical range (or NaN).
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Dotted path of the parameter, e.g. `front.spring_rate_n_per_m`.
        name: String,
        /// The offending value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// Newton's method found no static equilibrium (the vehicle cannot stand on its springs).
    #[error("no static equilibrium: {0}")]
    NoEquilibrium(&'static str),
    /// The integration produced a non-finite state.
    #[error("simulation diverged at t = {t:.3} s")]
    Diverged {
        /// Simulated time of the first non-finite state, s.
        t: f64,
    },
    /// A log cannot be read (or gives no wheelbase).
    #[error(transparent)]
    Log(#[from] crate::log::LogError),
    /// A caller-provided buffer is shorter than the result.
    #[error("output buffer holds {got} samples, {needed} are needed")]
    BufferTooSmall {
        /// Samples the result needs.
        needed: usize,
        /// Samples the buffer holds.
        got: usize,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = core::result::Result<T, E>;

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: name.into(), value, reason: "must be a finite number > 0" })
    }
}

/// Checks that `value` is finite and `>= 0`.
pub(crate) fn non_negative(name: &str, value: f64) -> Result<()> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: name.into(), value, reason: "must be a finite number >= 0" })
    }
}

/// Checks that `value` is finite and inside `[lo, hi]`.
pub(crate) fn in_range(name: &str, value: f64, lo: f64, hi: f64, reason: &'static str) -> Result<()> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: name.into(), value, reason })
    }
}

/// Checks that `value` is finite.
pub(crate) fn finite(name: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::InvalidParameter { name: name.into(), value, reason: "must be a finite number" })
    }
}
