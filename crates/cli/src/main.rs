//! The `vdamp` command line.
fn main() {}
