#!/usr/bin/env bash
# Every test and lint of the project, as CI runs it. Installs what it needs itself.
set -euo pipefail
cd "$(dirname "$0")/.."

# A run builds from scratch: incremental compilation would only cost time, in the build and in the tests (its
# code is slower, and the CLI's tests run two whole sweeps).
export CARGO_INCREMENTAL=0

step() { printf '\n==> %s (at %d s)\n' "$*" "$SECONDS" >&2; }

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

# Python: a venv of its own (target/venv, rebuilt on every run) with the package installed as the README
# documents it, `pip install '.[plot,pandas,dask]'` (maturin, release build), plus the test tools; then the
# Python tests (the README's blocks among them), mypy on the package and stubtest on the stub.
VENV=target/venv
PIP=("$VENV/bin/python" -m pip --disable-pip-version-check --quiet)
# The report test opens the reports in a real headless browser: Debian's Chromium, installed when missing.
step "Chromium for the report test (Debian's package)"
if ! command -v chromium >/dev/null 2>&1; then
    SUDO=()
    if [ "$(id -u)" -ne 0 ]; then SUDO=(sudo); fi
    export DEBIAN_FRONTEND=noninteractive
    "${SUDO[@]}" apt-get install -y -q chromium >/dev/null || {
        "${SUDO[@]}" apt-get update -q >/dev/null
        "${SUDO[@]}" apt-get install -y -q chromium >/dev/null
    }
fi
chromium --version
step "Python: venv with the test tools (maturin, pytest, mypy, websocket-client)"
python3 -m venv --clear "$VENV"
"${PIP[@]}" install maturin pytest mypy websocket-client
# `pip install .` is `pip wheel .` and an install of that wheel; done in two steps, the one abi3 wheel (CPython 3.9
# and later) is also installed into every other CPython 3.9+ this machine has, and a crossing judged there.
step "Python: pip wheel . (maturin, release build: the abi3 wheel)"
rm -rf target/wheels
"${PIP[@]}" wheel . --no-deps -w target/wheels
WHEEL=$(ls target/wheels/vdamp-*-cp39-abi3-*.whl)
step "Python: pip install '$WHEEL[plot,pandas,dask]'"
"${PIP[@]}" install "$WHEEL[plot,pandas,dask]"
step "Python: pytest"
"$VENV/bin/python" -m pytest python/tests -q
step "Python: mypy (strict) and stubtest"
"$VENV/bin/python" -m mypy
"$VENV/bin/python" -m mypy.stubtest vdamp._vdamp
# The oldest and the newest other CPython >= 3.9 found (pyenv's or on PATH), each with the one wheel.
OTHERS=$(for other in "${PYENV_ROOT:-$HOME/.pyenv}"/versions/3.*/bin/python3 python3.9 python3.10 python3.12 \
        python3.13 python3.14; do
    "$other" -c 'import sys, venv; v = sys.version_info; assert v >= (3, 9); print(f"{v[0]} {v[1]:03d} {sys.executable}")' \
        2>/dev/null || true
done | grep -v " $("$VENV/bin/python" -c 'import sys; print(f"{sys.version_info[1]:03d}")') " | sort -u -k1,2 | sed -n '1p;$p' | sort -u)
while read -r _ _ other; do
    [ -n "$other" ] || continue
    step "Python: the same wheel under $other"
    OTHER_VENV="target/venv-other"
    "$other" -m venv --clear "$OTHER_VENV"
    "$OTHER_VENV/bin/python" -m pip --disable-pip-version-check --quiet install "$WHEEL"
    "$OTHER_VENV/bin/python" python/tests/abi3_smoke.py
done <<< "$OTHERS"

step "done"
