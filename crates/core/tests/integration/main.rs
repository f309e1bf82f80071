//! Integration tests of vdamp-core (one binary; one module per area).
mod criterion;
mod model;
