# tools: the svolod command line (CLI11), one file per subcommand.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The memory policy of the executables that bake: huge pages for large operator new blocks
# (src/huge_page_new.cpp) and a fixed mmap threshold (src/mmap_threshold.cpp). An object library,
# so both are always linked in.
add_library(svolod_executable_memory OBJECT src/huge_page_new.cpp src/mmap_threshold.cpp)
add_library(svolod::executable_memory ALIAS svolod_executable_memory)
svolod_target_warnings(svolod_executable_memory)

# The evaluation's library: procedural shapes and the stability suite, which `svolod bench`
# reports and the tests (tests/test_stability.cpp) assert.
add_library(svolod_evaluation STATIC src/evaluation/shapes.cpp src/evaluation/stability.cpp)
add_library(svolod::evaluation ALIAS svolod_evaluation)
target_include_directories(svolod_evaluation PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(svolod_evaluation PUBLIC svolod::baker svolod::runtime PRIVATE svolod::scene)
svolod_target_warnings(svolod_evaluation)

add_executable(svolod
  src/main.cpp
  src/bake.cpp
  src/bench.cpp
  src/bench_assets.cpp
  src/bench_report.cpp
  src/cache.cpp
  src/compare.cpp
  src/example_city.cpp
  src/farm.cpp
  src/image_io.cpp
  src/inspect.cpp
  src/lowpoly.cpp
  src/output_paths.cpp
  src/progress.cpp
  src/quiet_stderr.cpp
  src/render.cpp
  src/scene_input.cpp
  src/scene_view.cpp
  src/staged_outputs.cpp
  src/svo_report.cpp)
find_package(OpenImageIOFixed REQUIRED)
find_package(TBB REQUIRED)
target_link_libraries(svolod PRIVATE svolod::executable_memory svolod::evaluation svolod::format svolod::baker svolod::runtime svolod::scene svolod::example_city svolod::farm CLI11::CLI11 TBB::tbb
  OpenImageIO::OpenImageIO
  nlohmann_json::nlohmann_json)
target_compile_definitions(svolod PRIVATE SVOLOD_VERSION="${PROJECT_VERSION}")
svolod_target_warnings(svolod)
