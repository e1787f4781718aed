#!/usr/bin/env bash
# The main job on the bundled corpus: port and translate every shader of the
# course notes, and report each finding at its original line.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo run --release --locked -q -- translate glsl --explain "$@"
