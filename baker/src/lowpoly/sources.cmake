target_sources(svolod_baker PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/simplify.cpp
  ${CMAKE_CURRENT_LIST_DIR}/write_obj.cpp)
