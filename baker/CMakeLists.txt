# baker: turns meshes into .svo files (the paper's Sections 4-6). It links format, never runtime.
find_package(embree 3 REQUIRED)
find_package(OpenSubdiv REQUIRED)  # cmake/FindOpenSubdiv.cmake
find_package(OpenImageIOFixed REQUIRED)  # cmake/FindOpenImageIOFixed.cmake
find_package(OpenMesh REQUIRED)
find_package(draco REQUIRED)
find_package(TinyGLTF REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(meshoptimizer REQUIRED)

add_library(svolod_baker
  src/bake.cpp
  src/material_eval.cpp
  src/mesh.cpp
  src/normal_fit.cpp
  src/json_input.cpp
  src/memory_budget.cpp
  src/texture_cache.cpp)
add_library(svolod::baker ALIAS svolod_baker)
target_include_directories(svolod_baker PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# TinyGLTF must come before draco: Debian's libdraco.so.7 (Draco 1.5.5) exports a private, older
# copy of tinygltf with a different layout, and the dynamic linker binds tinygltf::TinyGLTF::* to
# whichever library comes first in DT_NEEDED (with draco first every glTF load fails with "one
# or more FS callback not set"). import_gltf.cpp also checks this at run time.
target_link_libraries(svolod_baker
  PUBLIC svolod::format
  PRIVATE TinyGLTF::TinyGLTF embree OpenSubdiv::osdCPU OpenImageIO::OpenImageIO OpenMeshCore
          draco::draco TBB::tbb nlohmann_json::nlohmann_json XXHash::xxhash
          meshoptimizer::meshoptimizer)
target_compile_definitions(svolod_baker PRIVATE SVOLOD_VERSION="${PROJECT_VERSION}")
svolod_target_warnings(svolod_baker)
# Each stage of the pipeline lists its own sources; a missing list is an error, not a smaller
# build.
foreach(stage import tessellate sample svo lowpoly)
  include(src/${stage}/sources.cmake)
endforeach()
