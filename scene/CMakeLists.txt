# scene: scene files (JSON, glTF), LOD selection with aggregation groups (the paper's Section 4),
# the content-addressed bake cache, and preparing a RenderScene. It sits above baker and
# runtime; neither depends on it. The example city is its own library (example_city/).
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenImageIOFixed REQUIRED)
add_library(svolod_scene
  src/bake_cache.cpp
  src/bake_cache_clean.cpp
  src/cage_handle.cpp
  src/group_bake.cpp
  src/lod_selection.cpp
  src/lowpoly_group.cpp
  src/prepare.cpp
  src/resolution.cpp
  src/resource_estimate.cpp
  src/scene.cpp
  src/scene_gltf.cpp
  src/scene_json.cpp)
add_library(svolod::scene ALIAS svolod_scene)
target_include_directories(svolod_scene PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(svolod_scene
  PUBLIC svolod::baker svolod::runtime svolod::format
  PRIVATE TBB::tbb nlohmann_json::nlohmann_json XXHash::xxhash OpenImageIO::OpenImageIO)
target_compile_definitions(svolod_scene PRIVATE SVOLOD_VERSION="${PROJECT_VERSION}")
svolod_target_warnings(svolod_scene)
add_subdirectory(example_city)
