#!/usr/bin/env bash
# Installs the dependencies, builds lfdem and runs the whole test suite.
#   deploy/run-tests.sh            default suite (unit, physics, end-to-end)
#   LFDEM_BUILD_DIR=dir ...        build somewhere other than ./build
#   (the kill -9 soak and lfdemd_soak run as ctest label `soak`; the fuzz smoke after ctest)
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/install-deps.sh
BUILD="${LFDEM_BUILD_DIR:-build}"
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release
cmake --build "$BUILD" -j"$(nproc)"
# One OpenMP thread per simulation (see engine/include/lfdem/threads.hpp).
export OMP_THREAD_LIMIT=1 OPENBLAS_NUM_THREADS=1
(cd "$BUILD" && ctest --output-on-failure --timeout 900 "$@")
# Fuzz smoke: each libFuzzer target for 40 s (clang build in build-fuzz; LFDEM_FUZZ_SMOKE=0 skips).
if [ "${LFDEM_FUZZ_SMOKE:-1}" = 1 ]; then fuzz/run.sh smoke 40; fi
