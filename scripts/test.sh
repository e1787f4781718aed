#!/usr/bin/env bash
# The whole test suite (installs the system packages it needs first).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
# Mesa warns on every device without it; nothing reads it.
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-${TMPDIR:-/tmp}}"
cargo test --locked "$@"
