# Google Benchmark micro-benchmarks of the hot paths (commands, never timed tests; scripts/bench.sh runs them).
# The end-to-end figure on a bag is `liuw bench` (apps/cmd_bench.cpp); docs/benchmarks.md explains both.
find_package(benchmark REQUIRED)

add_executable(liuw_bench_core bench_core.cpp bench_voxel_map.cpp bench_scene.cpp)
target_link_libraries(liuw_bench_core PRIVATE liuw_core benchmark::benchmark Threads::Threads)
liuw_set_warnings(liuw_bench_core)
