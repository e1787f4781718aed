#!/usr/bin/env bash
# The main job on the bundled corpus: port and translate every shader of the
# course notes (findings at their original lines), check every uniform block
# and stage interface, and check every scene of scenes/ on the GPU (lavapipe
# here) against the f64 reference of its lighting model, pixel by pixel,
# and the fixed-function states of scenes/ff/ against Mesa's own pipeline.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-${TMPDIR:-/tmp}}"
# The release build: the code users run, at the speeds the README states
# (the test suite builds its own `ci` profile, scripts/test.sh).
cargo build --release --locked -q
bin=target/release/shadercheck
$bin translate glsl --explain
$bin layout
# The legacy corpus: GLSL 1.10/1.20 with fixed-function state, macros and
# an #include, ported the same way.
$bin translate glsl/legacy --explain
$bin layout --manifest glsl/legacy/programs.toml
# Every scene on the GPU against the CPU reference, every pixel; images
# (GPU, reference, error heatmap, class mask) under out/check/<scene>/.
$bin check --out-dir out/check
# Programs with no shaders: each fixed-function state of scenes/ff/, its
# generated program against its evaluation and Mesa's own pipeline.
$bin check scenes/ff --out-dir out/check-ff
# The hard cases of every lighting model, probed on the GPU: the notes' own
# programs have unstable ones (exit 1 is that finding, printed in full), the
# stable variants of glsl/stable/ none (exit 0).
status=0
$bin stability || status=$?
[ "$status" -le 1 ]
$bin stability glsl/stable
