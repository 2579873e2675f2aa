# format: the on-disk layout (SPEC.md), its codecs, writer and validating reader. It depends on
# nothing heavier than Imath (half floats) and xxHash (checksums), so any renderer can embed it.
find_package(Imath REQUIRED)

add_library(svolod_format
  src/atomic_file.cpp
  src/checksum.cpp
  src/codecs.cpp
  src/error.cpp
  src/frame.cpp
  src/morton.cpp
  src/reader.cpp
  src/records.cpp
  src/spec.cpp
  src/topology.cpp
  src/verify.cpp
  src/writer.cpp)
add_library(svolod::format ALIAS svolod_format)
target_include_directories(svolod_format PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(svolod_format PUBLIC svolod::math Imath::Imath PRIVATE XXHash::xxhash)
set_target_properties(svolod_format PROPERTIES POSITION_INDEPENDENT_CODE ON)
svolod_target_warnings(svolod_format)
