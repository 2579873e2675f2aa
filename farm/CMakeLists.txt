# farm: bake jobs for a farm. A plan of one job per LOD group (the same selection a render runs),
# the job runner that bakes one group into the content-addressed store, the status read from the
# store and the jobs' logs, and the engines that run the jobs: a local pool, or Slurm job arrays.
find_package(nlohmann_json 3 REQUIRED)
add_library(svolod_farm src/engine.cpp src/farm_internal.cpp src/job.cpp src/manifest.cpp
  src/status.cpp)
add_library(svolod::farm ALIAS svolod_farm)
target_include_directories(svolod_farm PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(svolod_farm PUBLIC svolod::scene PRIVATE nlohmann_json::nlohmann_json)
target_compile_definitions(svolod_farm PRIVATE SVOLOD_VERSION="${PROJECT_VERSION}")
svolod_target_warnings(svolod_farm)
