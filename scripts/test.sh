#!/usr/bin/env bash
# Installs the dependencies, builds the release preset and runs every test except
# benchmarks (ctest --preset release). The exit code is ctest's.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

./scripts/install-deps.sh --with-tests
cmake --preset release
cmake --build --preset release
status=0
ctest --preset release || status=$?
exit "$status"
