# `cmake --install build --prefix P`: the libraries a renderer or a tool links, their public
# headers, and a package config, so that another CMake project says
#   find_package(svolod REQUIRED COMPONENTS runtime)   # svolod::format and svolod::runtime
#   find_package(svolod REQUIRED COMPONENTS baker)     # svolod::format and svolod::baker
# (no components: runtime). One export set per library, so that a renderer embedding the runtime
# finds only the runtime's dependencies (Embree, oneTBB, OpenImageIO), never the baker's. The
# libraries are static: a consumer links their dependencies itself, which the config finds.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(svolod_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/svolod)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/math/include/ ${PROJECT_SOURCE_DIR}/format/include/
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set_target_properties(svolod_math PROPERTIES EXPORT_NAME math)
set_target_properties(svolod_format PROPERTIES EXPORT_NAME format)
install(TARGETS svolod_math svolod_format EXPORT svolodFormatTargets)
install(EXPORT svolodFormatTargets NAMESPACE svolod:: DESTINATION ${svolod_cmake_dir})
set(svolod_components format)
foreach(component runtime baker)
  if(TARGET svolod_${component})
    string(SUBSTRING ${component} 0 1 first)
    string(TOUPPER ${first} first)
    string(SUBSTRING ${component} 1 -1 rest)
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${component}/include/
      DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    set_target_properties(svolod_${component} PROPERTIES EXPORT_NAME ${component})
    install(TARGETS svolod_${component} EXPORT svolod${first}${rest}Targets)
    install(EXPORT svolod${first}${rest}Targets NAMESPACE svolod::
      DESTINATION ${svolod_cmake_dir})
    list(APPEND svolod_components ${component})
  endif()
endforeach()
if(TARGET svolod)
  install(TARGETS svolod RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/svolodConfig.cmake.in
  ${PROJECT_BINARY_DIR}/svolodConfig.cmake INSTALL_DESTINATION ${svolod_cmake_dir})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/svolodConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
# The project's own find modules: Debian ships no usable config for these (README, Builds).
install(FILES ${PROJECT_BINARY_DIR}/svolodConfig.cmake ${PROJECT_BINARY_DIR}/svolodConfigVersion.cmake
  ${CMAKE_CURRENT_LIST_DIR}/FindXXHash.cmake ${CMAKE_CURRENT_LIST_DIR}/FindOpenSubdiv.cmake
  ${CMAKE_CURRENT_LIST_DIR}/FindOpenImageIOFixed.cmake
  DESTINATION ${svolod_cmake_dir})
