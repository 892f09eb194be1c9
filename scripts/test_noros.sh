#!/usr/bin/env bash
# The build without any ROS package (-DLIUW_BUILD_ROS=OFF), as scripts/test.sh runs it:
#   1. configures and builds it in build-noros/ (shared libraries, as the ROS build makes them, so that ccache
#      reuses the objects of build/),
#   2. checks that no ROS package was searched for and no ROS header or library went into any target,
#   3. runs its tests (unit, and the end-to-end test of every non-ROS1 container),
#   4. installs it into build-noros/install and builds and runs tests/consumer/ against the installed tree.
#   scripts/test_noros.sh [JOBS] [extra cmake arguments, e.g. -DCMAKE_CXX_COMPILER_LAUNCHER=ccache]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
JOBS="${1:-$(nproc)}"
shift || true
BUILD="$ROOT/build-noros"

echo "== build without ROS (-DLIUW_BUILD_ROS=OFF) in build-noros/"
cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DLIUW_BUILD_ROS=OFF -DLIUW_BUILD_BENCH=OFF -DBUILD_SHARED_LIBS=ON \
  "$@" >/dev/null
cmake --build "$BUILD" -j"$JOBS"

echo "== no ROS in build-noros/"
ros='/(ros|rosbag|rosbag_storage|roscpp|roscpp_serialization|sensor_msgs|std_msgs|geometry_msgs|nav_msgs|rostime|cpp_common)/'
if grep -qE '^(rosbag_storage|roscpp|roscpp_serialization|catkin|genmsg|sensor_msgs)_DIR:' "$BUILD/CMakeCache.txt"; then
  echo "test_noros: a ROS package was searched for:"; grep -E '^(rosbag_storage|roscpp|catkin|sensor_msgs)_DIR:' "$BUILD/CMakeCache.txt"
  exit 1
fi
# Every header every object was compiled from (the compilers' dependency files) and every link line.
deps=$(find "$BUILD" \( -name '*.o.d' -o -name compiler_depend.make \) -print)
[ -n "$deps" ] || { echo "test_noros: no dependency files found in $BUILD"; exit 1; }
# shellcheck disable=SC2086
if grep -lE "/usr/include$ros" $deps >/dev/null; then
  echo "test_noros: ROS headers were included:"; grep -hoE "/usr/include$ros[^ ]*" $deps | sort -u | head; exit 1
fi
if find "$BUILD" -name link.txt -print0 | xargs -0 grep -lE 'librosbag|libroscpp|librostime|libcpp_common|libroslz4' >/dev/null; then
  echo "test_noros: a target links a ROS library"; exit 1
fi
if ldd "$BUILD/apps/liuw" | grep -E 'librosbag|libroscpp|librostime|libcpp_common'; then
  echo "test_noros: liuw loads a ROS library"; exit 1
fi
echo "test_noros: no ROS package searched, no ROS header among the dependency files of $(echo "$deps" | wc -l) objects, no ROS library linked"

echo "== ctest (build-noros/)"
(cd "$BUILD" && ctest --output-on-failure -j2 --timeout 900 -L 'unit|e2e')

echo "== install build-noros/ and build tests/consumer/ against it"
rm -rf "$BUILD/install" "$BUILD/consumer"
cmake --install "$BUILD" --prefix "$BUILD/install" >/dev/null
cmake -S tests/consumer -B "$BUILD/consumer" -DCMAKE_PREFIX_PATH="$BUILD/install" -DCMAKE_BUILD_TYPE=Release "$@" \
  | grep -E "^-- liuw " || true
cmake --build "$BUILD/consumer" -j"$JOBS" >/dev/null
"$BUILD/consumer/consumer"
