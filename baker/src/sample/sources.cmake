target_sources(svolod_baker PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/mesh_components.cpp
  ${CMAKE_CURRENT_LIST_DIR}/embree_scene.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sample_six_axes.cpp
  ${CMAKE_CURRENT_LIST_DIR}/voxel_lower_bound.cpp)
