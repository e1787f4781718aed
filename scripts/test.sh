#!/usr/bin/env bash
# The whole test suite (installs the system packages it needs first).
set -euo pipefail
cd "$(dirname "$0")/.."
# chromium: the browser's WebGPU compiles the WGSL (tests/it/browser.rs), and
# the report test opens the HTML report of a check run.
bash scripts/setup.sh chromium
# Mesa warns on every device without it; nothing reads it.
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-${TMPDIR:-/tmp}}"
# The `ci` profile (Cargo.toml): release semantics, built in a fraction of
# a release build's time. The workspace: this crate (its unit, integration
# and doc tests) and the user's crate of examples/snapshot-tests.
cargo test --profile ci --locked --workspace "$@"
