//! Integration tests of vdamp-core (one binary; one module per area).
mod criterion;
mod fleet_registry;
mod model;
mod nhtsa;
