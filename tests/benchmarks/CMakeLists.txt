# Benchmarks: speed and memory figures, never run as tests.
find_package(benchmark REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
add_executable(bench_bake bench_bake.cpp)
# Embree and TBB directly: the floor (Embree's build and raw rays) is measured beside the bakes.
target_link_libraries(bench_bake PRIVATE svolod::executable_memory svolod::baker svolod_test_support
  benchmark::benchmark embree TBB::tbb)
target_compile_definitions(bench_bake PRIVATE SVOLOD_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
svolod_target_warnings(bench_bake)

add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE svolod::executable_memory svolod::baker svolod::runtime benchmark::benchmark)
target_compile_definitions(bench_render PRIVATE SVOLOD_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
svolod_target_warnings(bench_render)
