#!/usr/bin/env bash
# Builds the libFuzzer targets with clang in build-fuzz and runs each for a bounded time.
#   scripts/fuzz.sh [SECONDS_PER_TARGET=60] [TARGET...]      e.g. scripts/fuzz.sh 300 config
# New interesting inputs go to build-fuzz/corpus_<target>/ (the kept regression inputs in tests/io/corpus/<target>/
# seed the run). A crash leaves crash-* in build-fuzz/artifacts/: fix the bug, then copy the input into
# tests/io/corpus/<target>/ so that test_io_corpus replays it forever.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${LIUW_FUZZ_BUILD:-$ROOT/build-fuzz}"
SECONDS_PER_TARGET="${1:-60}"
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=(pointcloud2 config bag_salvage mcap cdr rosbag2)

# Debian's python3 for the ROS CMake helpers, not a pyenv/venv one.
export PATH="/usr/bin:$PATH"
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ -DLIUW_BUILD_FUZZ=ON \
  -DLIUW_BUILD_TESTS=OFF -DLIUW_BUILD_BENCH=OFF -DLIUW_BUILD_ROS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build "$BUILD" -j2 --target "${TARGETS[@]/#/fuzz_}"

mkdir -p "$BUILD/artifacts"
status=0
for t in "${TARGETS[@]}"; do
  mkdir -p "$BUILD/corpus_$t"
  echo "== fuzz_$t for ${SECONDS_PER_TARGET}s"
  if ! ASAN_OPTIONS=detect_leaks=0 "$BUILD/fuzz/fuzz_$t" -max_total_time="$SECONDS_PER_TARGET" \
      -timeout=10 -rss_limit_mb=1024 -print_final_stats=1 -artifact_prefix="$BUILD/artifacts/$t-" \
      "$BUILD/corpus_$t" "$ROOT/tests/io/corpus/$t" 2>"$BUILD/fuzz_$t.log"; then
    echo "fuzz_$t: CRASH, see $BUILD/fuzz_$t.log and $BUILD/artifacts/"
    status=1
  fi
  grep -E "stat::number_of_executed_runs|Done [0-9]+ runs" "$BUILD/fuzz_$t.log" | tail -2 || true
done
exit $status
