#!/usr/bin/env bash
# Runs the unit tests under ThreadSanitizer with clang and LLVM's OpenMP runtime, whose TSan
# tool (archer) every test loads, so that OpenMP's barriers are seen and reports are real.
# Installs clang and libomp if missing (Debian 12). Compilers: TSAN_CC / TSAN_CXX, default
# clang-14 / clang++-14. The exit code is ctest's.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

./scripts/install-deps.sh --with-tsan
CC="${TSAN_CC:-clang-14}" CXX="${TSAN_CXX:-clang++-14}" cmake --preset tsan-clang
cmake --build --preset tsan-clang
status=0
ctest --preset tsan-clang || status=$?
exit "$status"
