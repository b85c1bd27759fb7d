#!/usr/bin/env bash
# The fuzzing commands (libFuzzer, clang, address + undefined sanitizers).
#   fuzz/run.sh TARGET RUNS [SECONDS]   run TARGET for RUNS inputs (or SECONDS, if given first)
#   fuzz/run.sh smoke [SECONDS]         every smoke target for SECONDS each (default 40); CI runs this
#   fuzz/run.sh seeds                   rewrite the generated seeds in fuzz/corpus/
# TARGET: spec_parser | configuration_text | checkpoint_reader | results_log | worker_status |
# slurm_output | sweep_body | http_request (the smoke), or
# checkpoint_hdf5 (HDF5 without the checkpoint header: a known libhdf5 out-of-memory, not smoked)
# Builds in ${LFDEM_FUZZ_BUILD_DIR:-build-fuzz} (clang, LFDEM_BUILD_FUZZ=ON). New inputs go to
# BUILD/corpus-work/TARGET; the committed corpus fuzz/corpus/TARGET is read, never written.
# Exit status: 0 when no crash, hang, leak or sanitizer report; libFuzzer's otherwise (the
# failing input is saved as BUILD/artifacts/TARGET-*).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD="${LFDEM_FUZZ_BUILD_DIR:-build-fuzz}"
SMOKE_TARGETS="spec_parser configuration_text checkpoint_reader results_log"
SMOKE_TARGETS="$SMOKE_TARGETS worker_status slurm_output sweep_body http_request"
TARGETS="$SMOKE_TARGETS checkpoint_hdf5"

configure() {
  local launcher=()
  if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
    -DCMAKE_CXX_COMPILER=clang++ -DLFDEM_BUILD_FUZZ=ON -DLFDEM_BUILD_TESTS=OFF \
    "${launcher[@]}" >/dev/null
}

build() { cmake --build "$BUILD" -j"${LFDEM_FUZZ_JOBS:-2}" --target "$@" >/dev/null; }

run_one() {  # target runs seconds
  local target=$1 runs=$2 seconds=$3
  case " $TARGETS " in *" $target "*) ;; *) echo "unknown target '$target' (one of: $TARGETS)" >&2; exit 2 ;; esac
  mkdir -p "$BUILD/corpus-work/$target" "$BUILD/artifacts"
  echo "== $target: runs=$runs max_total_time=${seconds}s"
  ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1}" LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp" \
  "$BUILD/fuzz_$target" -runs="$runs" -max_total_time="$seconds" -timeout=30 \
    -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$BUILD/artifacts/$target-" \
    "$BUILD/corpus-work/$target" "fuzz/corpus/$target"
}

case "${1:-}" in
  smoke)
    seconds="${2:-40}"
    configure
    build $(for t in $SMOKE_TARGETS; do echo "fuzz_$t"; done)
    for t in $SMOKE_TARGETS; do run_one "$t" -1 "$seconds"; done
    ;;
  seeds)
    configure
    build fuzz_make_seeds
    tmp=$(mktemp -d)
    "$BUILD/fuzz_make_seeds" "$tmp" >/dev/null
    cp "$tmp"/ckpt-*.h5 fuzz/corpus/checkpoint_reader/seed-checkpoint.h5
    cp "$tmp"/ckpt-*.h5 fuzz/corpus/checkpoint_hdf5/seed-checkpoint.h5
    cp "$tmp/results.log" fuzz/corpus/results_log/seed-results.log
    rm -rf "$tmp"
    ;;
  ""|-h|--help)
    sed -n '2,12p' "$0"
    exit 2
    ;;
  *)
    [ $# -ge 2 ] || { echo "usage: fuzz/run.sh TARGET RUNS [SECONDS]" >&2; exit 2; }
    configure
    build "fuzz_$1"
    run_one "$1" "$2" "${3:-0}"
    ;;
esac
