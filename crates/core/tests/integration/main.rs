//! The integration tests of vdamp-core, in one test binary (one link step instead of one per file).
mod criterion;
// The compiled-in limits are JSON: with `serde`, which `cargo test --workspace` enables through the CLI.
#[cfg(feature = "serde")]
mod faults;
mod fleet_registry;
mod log_reader;
mod model;
mod nhtsa;
mod sensitivity;
mod sweep;
mod validation;
