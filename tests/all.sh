#!/usr/bin/env bash
# Every test and lint of the project, as CI runs it. Installs what it needs itself.
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\n==> %s\n' "$*" >&2; }

step "cargo fmt --check"
cargo fmt --all -- --check
step "cargo clippy (all targets, warnings are errors)"
cargo clippy --workspace --all-targets --locked -- -D warnings
step "cargo doc (warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked
step "vdamp-core without default features (no_std + alloc)"
cargo build -p vdamp-core --no-default-features --locked
step "cargo test"
cargo test --workspace --locked
