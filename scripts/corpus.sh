#!/usr/bin/env bash
# The main job on the bundled corpus: port and translate every shader of the
# course notes (findings at their original lines), check every uniform block
# and stage interface, and render every scene of scenes/ on the GPU (lavapipe
# here) into out/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-${TMPDIR:-/tmp}}"
cargo build --release --locked -q
bin=target/release/shadercheck
$bin translate glsl --explain
$bin layout
mkdir -p out
for scene in scenes/*.toml; do
  name=$(basename "$scene" .toml)
  $bin render --scene "$scene" --out "out/$name.png" --raw "out/$name.pfm"
done
