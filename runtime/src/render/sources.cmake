find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenImageIOFixed REQUIRED)  # cmake/FindOpenImageIOFixed.cmake: environment maps
target_link_libraries(svolod_runtime PRIVATE embree TBB::tbb OpenImageIO::OpenImageIO)
target_sources(svolod_runtime PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/camera.cpp
  ${CMAKE_CURRENT_LIST_DIR}/environment_map.cpp
  ${CMAKE_CURRENT_LIST_DIR}/group_view.cpp
  ${CMAKE_CURRENT_LIST_DIR}/image_error.cpp
  ${CMAKE_CURRENT_LIST_DIR}/normal_divergence.cpp
  ${CMAKE_CURRENT_LIST_DIR}/path_tracer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/render_scene.cpp
  ${CMAKE_CURRENT_LIST_DIR}/texture_lookup.cpp)
