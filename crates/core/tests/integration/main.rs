//! The integration tests of vdamp-core, in one test binary (one link step instead of one per file).

mod log_reader;
