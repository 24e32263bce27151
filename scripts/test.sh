#!/usr/bin/env bash
# The test command of the README (and of CI): on a fresh Debian 12 machine as root,
# installs OpenFOAM v1912 and builds the plugin (both idempotent), then runs the whole test
# suite in release mode (the OpenFOAM cases and the stability sweep are too slow in debug).
#
#   scripts/test.sh [extra cargo test args]
set -euo pipefail
REPO_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$REPO_DIR"
bash scripts/build-plugin.sh
export CI="${CI:-true}"   # missing OpenFOAM or plugin fails the tests instead of skipping
cargo test --release --all-targets "$@"
