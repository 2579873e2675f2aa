# example_city: the built-in procedural city (svolod example-city, the main job's scene). Demo
# content, not part of scene/: it only writes a scene file, its meshes and its textures, so it
# needs the format's atomic writes, JSON and OpenImageIO, and nothing of scenes or selection.
find_package(nlohmann_json 3 REQUIRED)
find_package(OpenImageIOFixed REQUIRED)
add_library(svolod_example_city
  src/example_city.cpp
  src/example_city_building.cpp
  src/example_city_cage.cpp
  src/example_city_layout.cpp
  src/example_city_props.cpp
  src/example_city_texture.cpp)
add_library(svolod::example_city ALIAS svolod_example_city)
target_include_directories(svolod_example_city
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(svolod_example_city
  PUBLIC svolod::format
  PRIVATE nlohmann_json::nlohmann_json OpenImageIO::OpenImageIO)
svolod_target_warnings(svolod_example_city)
