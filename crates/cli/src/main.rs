//! The `vdamp` command line.

// Temporary, until `Command::Fleet(FleetArgs)` is wired in: compiled with the tests only, so the stub binary
// carries no unused code.
#[cfg(test)]
mod fleet;

fn main() {}
