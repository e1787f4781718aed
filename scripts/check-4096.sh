#!/usr/bin/env bash
# The README's 4096x4096 check: the per-pixel sphere scene of
# scenes/sphere-phong-directional.toml at 4096 px (images written), with its
# wall time and peak resident memory.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
{
  echo "manifest = \"$PWD/glsl/programs.toml\""
  sed -e 's/^width = 257$/width = 4096/; s/^height = 257$/height = 4096/' scenes/sphere-phong-directional.toml
} > "$dir/phong-4096.toml"
grep -q '^width = 4096$' "$dir/phong-4096.toml" || { echo "check-4096: the scene's size line changed" >&2; exit 2; }
cargo build --release --locked -q
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-${TMPDIR:-/tmp}}"
/usr/bin/time -f "%e s wall, %M KB peak resident" target/release/shadercheck check "$dir/phong-4096.toml" --out-dir "$dir/out"
