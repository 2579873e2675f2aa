# math: the basic geometric types every library shares (Vec2, Vec3, Box3, Transform). Header-only
# and dependency-free, at the bottom of the build below format.
add_library(svolod_math INTERFACE)
add_library(svolod::math ALIAS svolod_math)
target_include_directories(svolod_math INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
