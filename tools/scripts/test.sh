#!/usr/bin/env bash
# Builds and runs every test: the whole tool under ASan+UBSan for the format tests and the
# hostile-input suite, the reader's libFuzzer target for a bounded time (SVOLOD_FUZZ_SECONDS,
# default 60) and the mesh importers' for a fixed count, then the full Release suite, whose ctest
# summary closes the output. Exits non-zero when anything fails.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
jobs=$(nproc)
bash "$root/tools/scripts/setup.sh" --deps-only

# ccache keys on paths relative to the checkout, so a fresh clone elsewhere (CI's) reuses what
# an earlier build compiled.
export CCACHE_BASEDIR="$root"

echo "== the whole tool under AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/):"
echo "   the format tests and the hostile-input suite"
# -O1 with line tables only: readable stack traces for less compile time than -O2 -g.
cmake -S "$root" -B "$root/build-asan" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1" -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1" \
  -DSVOLOD_SANITIZE=ON -DSVOLOD_FORMAT_ONLY=OFF -DSVOLOD_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$root/build-asan" --target svolod test_codecs test_topology test_roundtrip \
  test_corruption
ctest --test-dir "$root/build-asan" --output-on-failure -j "$jobs" -L format
ctest --test-dir "$root/build-asan" --output-on-failure -j "$jobs" -R '^hostile_input_'

echo "== fuzzing the reader for ${SVOLOD_FUZZ_SECONDS:-60} s and the mesh importers (build-fuzz/)"
cmake -S "$root" -B "$root/build-fuzz" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DSVOLOD_FUZZ=ON \
  -DSVOLOD_FUZZ_SECONDS="${SVOLOD_FUZZ_SECONDS:-60}" >/dev/null
cmake --build "$root/build-fuzz"
ctest --test-dir "$root/build-fuzz" --output-on-failure

echo "== every test, Release (build/)"
cmake -S "$root" -B "$root/build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
# setup.sh's list must install every file the CMake packages reference, on a fresh machine too.
bash "$root/tools/scripts/check_imported_files.sh" "$root/build"
cmake --build "$root/build"
ctest --test-dir "$root/build" --output-on-failure -j "$jobs"
