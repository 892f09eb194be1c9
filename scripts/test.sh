#!/usr/bin/env bash
# The whole test suite, as a new user or CI runs it (README "Run the tests"; .ci/run calls this file):
#   1. installs the Debian packages (scripts/install-deps.sh),
#   2. configures and builds everything (Release) in build/, runs ctest (unit, integration, ROS node replay),
#   3. builds without any ROS package (-DLIUW_BUILD_ROS=OFF) in build-noros/, checks that no ROS header or library
#      went into it, runs its tests, installs it and builds the consumer project tests/consumer/ against the
#      installed tree (find_package(liuw)),
#   4. builds the unit tests again with ASan+UBSan in build-asan/ and runs them,
#   5. builds the threaded tests (parallel_for's pool, deskew on threads, the read-ahead reader) with ThreadSanitizer
#      in build-tsan/ and runs them,
#   6. runs each libFuzzer target for a short bounded time (scripts/fuzz.sh).
# ccache, when installed (scripts/install-deps.sh installs it), is used by every build: the ROS-free build then
# recompiles only what differs. Environment: LIUW_TEST_JOBS (build jobs, default nproc), LIUW_SKIP_NOROS=1,
# LIUW_SKIP_ASAN=1, LIUW_SKIP_TSAN=1, LIUW_SKIP_FUZZ=1, LIUW_FUZZ_SECONDS.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
JOBS="${LIUW_TEST_JOBS:-$(nproc)}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
$SUDO bash scripts/install-deps.sh
# Debian's python3 and ROS tools first (a pyenv/venv python3 cannot see python3-rosbag or ament helpers).
export PATH="/usr/bin:$PATH"

LAUNCHER=()
if command -v ccache >/dev/null; then
  export CCACHE_BASEDIR="$ROOT"
  LAUNCHER=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi

echo "== build (Release) in build/"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DPYTHON_EXECUTABLE=/usr/bin/python3 "${LAUNCHER[@]}" >/dev/null
cmake --build build -j"$JOBS"
echo "== ctest (build/)"
(cd build && ctest --output-on-failure -j2 --timeout 900)

if [ "${LIUW_SKIP_NOROS:-0}" != "1" ]; then
  bash scripts/test_noros.sh "$JOBS" "${LAUNCHER[@]}"
fi

if [ "${LIUW_SKIP_ASAN:-0}" != "1" ]; then
  echo "== unit tests under AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/"
  # With ROS1, so that the ROS1 bag reader's tests run under the sanitizers too (the node is not a test target).
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLIUW_SANITIZE=ON \
    -DLIUW_BUILD_BENCH=OFF -DPYTHON_EXECUTABLE=/usr/bin/python3 "${LAUNCHER[@]}" >/dev/null
  UNIT_TARGETS=$(cmake --build build-asan --target help | awk '/^\.\.\. test_/{print $2}' | grep -v -E '^test_(faults|ros|apps)' || true)
  # shellcheck disable=SC2086
  cmake --build build-asan -j"$JOBS" --target $UNIT_TARGETS
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
     ctest --output-on-failure -j2 --timeout 900 -L unit)
fi

if [ "${LIUW_SKIP_TSAN:-0}" != "1" ]; then
  # The threaded code: parallel_for's own thread pool (TBB is left out: its runtime is not instrumented, so TSan
  # cannot see its synchronisation) and liuw run's read-ahead reader.
  echo "== threaded tests under ThreadSanitizer in build-tsan/"
  cmake -S . -B build-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLIUW_TSAN=ON -DCMAKE_DISABLE_FIND_PACKAGE_TBB=ON \
    -DLIUW_BUILD_ROS=OFF -DLIUW_BUILD_BENCH=OFF -DPYTHON_EXECUTABLE=/usr/bin/python3 "${LAUNCHER[@]}" >/dev/null
  cmake --build build-tsan -j"$JOBS" --target test_parallel test_deskew test_io_read_ahead
  (cd build-tsan && TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
     ctest --output-on-failure -j2 --timeout 900 -R '^(Parallel|Deskew|ReadAhead)\.')
fi

if [ "${LIUW_SKIP_FUZZ:-0}" != "1" ]; then
  echo "== libFuzzer targets, ${LIUW_FUZZ_SECONDS:-10} s each"
  bash scripts/fuzz.sh "${LIUW_FUZZ_SECONDS:-10}"
fi
echo "liuw: all tests passed"
