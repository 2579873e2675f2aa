target_sources(svolod_baker PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/build_svo.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cluster_brdf.cpp
  ${CMAKE_CURRENT_LIST_DIR}/coverage.cpp)
