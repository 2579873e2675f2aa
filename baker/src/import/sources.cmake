# The importers: one reader per file (see import_internal.h), dispatched by import.cpp.
target_sources(svolod_baker PRIVATE
  ${CMAKE_CURRENT_LIST_DIR}/import.cpp
  ${CMAKE_CURRENT_LIST_DIR}/import_openmesh.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ply.cpp
  ${CMAKE_CURRENT_LIST_DIR}/obj_extras.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mtl.cpp
  ${CMAKE_CURRENT_LIST_DIR}/import_draco.cpp
  ${CMAKE_CURRENT_LIST_DIR}/import_gltf.cpp
  ${CMAKE_CURRENT_LIST_DIR}/material_file.cpp)
