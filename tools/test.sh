#!/usr/bin/env bash
# The whole test suite, as CI runs it (.ci/run calls exactly this):
#  1. a release build with warnings as errors and every test: unit tests, the reference
#     comparisons, the fuzzers, and the tests on a real SocketCAN bus (vcan natively, or inside
#     User-Mode Linux where the kernel has no CAN);
#  2. the same build under AddressSanitizer + UndefinedBehaviorSanitizer and its tests, except
#     those that boot User-Mode Linux (ASan's shadow memory does not fit its address space), the
#     fuzzers (already built with both sanitizers) and the Python-only checks. At -O1 -g1 and
#     without the vcan tests and the benchmarks, which it does not run: compiling is most of
#     CI's time, and -O1 halves it against -O2 -g while ASan still reports file and line.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/tools/install-deps.sh"
jobs=$(nproc)
# ccache (Debian's): a rebuild of unchanged sources costs a cache look-up. The base directory
# makes its keys relative to this checkout, so a fresh clone elsewhere hits the same cache.
export CCACHE_BASEDIR="$root"
launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)

cmake -S "$root" -B "$root/build/release" -G Ninja -DCMAKE_BUILD_TYPE=Release -DHANDRIG_WERROR=ON "${launcher[@]}"
cmake --build "$root/build/release" -j "$jobs"
ctest --test-dir "$root/build/release" -j "$jobs" --output-on-failure

cmake -S "$root" -B "$root/build/sanitize" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo "${launcher[@]}" \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" -DHANDRIG_WERROR=ON -DHANDRIG_SANITIZE=ON \
  -DHANDRIG_CANOPEN_FUZZ=OFF -DHANDRIG_WITH_VCAN_TESTS=OFF -DHANDRIG_WITH_BENCHMARKS=OFF
cmake --build "$root/build/sanitize" -j "$jobs"
ctest --test-dir "$root/build/sanitize" -j "$jobs" --output-on-failure -LE "vcan|fuzz|reference"
