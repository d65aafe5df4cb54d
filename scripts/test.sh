#!/usr/bin/env bash
# Installs, builds and runs the test suite.
#
#   scripts/test.sh [ctest args]   the default suite: every test not labelled
#                                  slow (engine, app, render, gui, lammps, the
#                                  replay of the fuzz corpora)
#   scripts/test.sh --all          that, then the slow tests (the soak test,
#                                  reproduce at its quick scale), a bounded
#                                  fuzz run of each reader (clang, libFuzzer,
#                                  AddressSanitizer + UBSan) and the whole
#                                  suite again under AddressSanitizer + UBSan
set -euo pipefail
cd "$(dirname "$0")/.."
all=0
if [ "${1:-}" = "--all" ]; then
  all=1
  shift
fi
bash scripts/setup.sh release
ctest --preset release -j2 "$@"
if [ "$all" = 1 ]; then
  ctest --preset release-all -L slow
  # libFuzzer needs clang: only the harnesses and their seed maker are built
  cmake --preset fuzz > /dev/null
  cmake --build --preset fuzz --target fuzz_preset fuzz_checkpoint fuzz_script make_checkpoint_seeds
  ctest --preset fuzz -j2
  cmake --preset asan > /dev/null
  cmake --build --preset asan
  ctest --preset asan -j2
  ctest --preset asan-gui
fi
