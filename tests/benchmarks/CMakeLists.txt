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
# Opt-in (-DSVOLOD_BENCH_OPENVDB=ON): OpenVDB's meshToLevelSet on the same mesh, the volume
# builder a studio already has (libopenvdb-dev, Debian 12, which setup.sh does not install: no
# other target needs it). Its headers include Boost's (libboost-dev), which the package does not
# depend on.
option(SVOLOD_BENCH_OPENVDB "bench_bake: compare with OpenVDB's meshToLevelSet" OFF)
if(SVOLOD_BENCH_OPENVDB)
  find_path(OPENVDB_INCLUDE_DIR openvdb/openvdb.h REQUIRED)
  find_path(OPENVDB_BOOST_INCLUDE_DIR boost/numeric/conversion/conversion_traits.hpp REQUIRED)
  find_library(OPENVDB_LIBRARY openvdb REQUIRED)
  target_compile_definitions(bench_bake PRIVATE SVOLOD_HAVE_OPENVDB=1)
  target_include_directories(bench_bake SYSTEM PRIVATE ${OPENVDB_INCLUDE_DIR})
  target_link_libraries(bench_bake PRIVATE ${OPENVDB_LIBRARY})
endif()

add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE svolod::executable_memory svolod::baker svolod::runtime benchmark::benchmark)
target_compile_definitions(bench_render PRIVATE SVOLOD_SHARED_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
svolod_target_warnings(bench_render)
