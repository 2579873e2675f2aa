# runtime: what a renderer embeds to use baked files. It links format, never baker.
add_library(svolod_runtime
  src/math.cpp
  src/svo_object.cpp)
add_library(svolod::runtime ALIAS svolod_runtime)
target_include_directories(svolod_runtime PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(svolod_runtime PUBLIC svolod::format)
svolod_target_warnings(svolod_runtime)
# Parts of the runtime list their own sources; a missing list is an error, not a smaller build.
foreach(part shading render)
  include(src/${part}/sources.cmake)
endforeach()
