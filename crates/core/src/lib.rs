//! # vdamp-core
//!
//! The engine of vdamp, which tells from one slow drive over a speed bump whether a car's shock absorbers
//! are worn. It holds the five-mass full-vehicle model and its simulation ([`model`], [`sim`]), the road
//! ([`road`]), the box's sensor effects ([`sensor`]) and the fleet parameter space ([`fleet`]) and the estimation rules for fleet vehicles
//! ([`estimate`]), the criterion's stages ([`criterion`]), the combined method ([`combined`]), the verdict
//! ([`evaluator`]), random validation sets with their truth ([`validation`]), the fleet sweep ([`sweep`]) and
//! the paper's elementary effect analysis ([`sensitivity`]).
//!
//! The core is pure: no files, no printing, no threads. Set-up allocates; running a simulation does not
//! allocate inside its steps. Without the default `std` feature it builds as `no_std` + `alloc`.
#![cfg_attr(not(feature = "std"), no_std)]
#![deny(clippy::print_stdout, clippy::print_stderr, clippy::dbg_macro)]

extern crate alloc;

pub mod combined;
pub mod criterion;
pub mod envelope;
pub mod error;
pub mod estimate;
pub mod evaluator;
pub mod fleet;
pub mod judge;
pub mod log;
mod math;
pub mod model;
pub mod report;
pub mod rng;
pub mod road;
pub mod sample;
pub mod sensitivity;
pub mod sensor;
pub mod signal;
pub mod sim;
pub mod sweep;
pub mod threshold;
pub mod validation;
pub mod vector;
pub mod vehicle;

pub use error::{Error, Result};
pub use log::{Log, LogError, LogErrorKind, LogMeta, ReadOptions};
pub use math::G;
pub use road::{Bump, BumpShape};
pub use sample::{Sample, SAMPLE_RATE_HZ};
pub use sensor::SensorModel;
pub use sim::{Scenario, Simulation, Truth};
pub use vehicle::{Axle, AxleConcept, DamperCurve, SpringCurve, Tire, Vehicle};
