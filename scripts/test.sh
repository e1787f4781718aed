#!/usr/bin/env bash
# The whole test suite (installs the system packages it needs first).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
cargo test --locked "$@"
