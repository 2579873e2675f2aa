# The test suite. Labels: "format" tests need only format/ (they also run in the sanitizer
# build), "baker", "runtime" and "cli" need the rest.
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(svolod_test_support STATIC support/random_octree.cpp support/file_bytes.cpp
  support/cli.cpp support/statistics.cpp support/process_memory.cpp)
if(NOT SVOLOD_FORMAT_ONLY)
  add_library(svolod_test_shapes INTERFACE)  # support/shapes.h: the evaluation's shapes
  target_include_directories(svolod_test_shapes INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(svolod_test_shapes INTERFACE svolod::evaluation)
endif()
target_include_directories(svolod_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(svolod_test_support PUBLIC svolod::format PRIVATE XXHash::xxhash)
svolod_target_warnings(svolod_test_support)

if(SVOLOD_FUZZ)
  add_subdirectory(fuzz)
  return()
endif()

function(svolod_add_test name label)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE svolod_test_support GTest::gtest_main ${ARGN})
  svolod_target_warnings(${name})
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} TIMEOUT 600 DISCOVERY_TIMEOUT 120)
endfunction()

svolod_add_test(test_codecs format)
svolod_add_test(test_topology format)
svolod_add_test(test_roundtrip format)
target_compile_definitions(test_roundtrip PRIVATE SVOLOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
svolod_add_test(test_corruption format)

if(NOT SVOLOD_FORMAT_ONLY)
  find_package(nlohmann_json 3 REQUIRED)
  # Tests that read ../shared/data skip themselves when it is absent.
  set(SVOLOD_SHARED_DATA ${PROJECT_SOURCE_DIR}/../shared/data)
  svolod_add_test(test_baker_math baker svolod::baker)
  find_package(OpenImageIOFixed REQUIRED)  # tests write small textures
  foreach(stage_test test_import test_tessellate test_sample test_svo_build test_bake_cli
      test_lowpoly)
    svolod_add_test(${stage_test} baker svolod::baker svolod::runtime svolod_test_shapes
      OpenImageIO::OpenImageIO)
    target_compile_definitions(${stage_test} PRIVATE
      SVOLOD_SHARED_DATA="${SVOLOD_SHARED_DATA}" SVOLOD_BIN="$<TARGET_FILE:svolod>"
      SVOLOD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${stage_test} svolod)
  endforeach()
  svolod_add_test(test_runtime_locate runtime svolod::runtime)
  svolod_add_test(test_coverage baker svolod::baker svolod::runtime svolod_test_shapes)
  svolod_add_test(test_executable_memory cli svolod::executable_memory)
  foreach(runtime_test test_disney_brdf test_normal_sampling test_traversal test_render)
    svolod_add_test(${runtime_test} runtime svolod::runtime svolod_test_shapes)
    target_compile_definitions(${runtime_test} PRIVATE
      SVOLOD_SHARED_DATA="${SVOLOD_SHARED_DATA}" SVOLOD_BIN="$<TARGET_FILE:svolod>")
  endforeach()
  # The lights test writes environment maps with OpenImageIO.
  svolod_add_test(test_lights runtime svolod::runtime svolod_test_shapes OpenImageIO::OpenImageIO)
  svolod_add_test(test_textures runtime svolod::runtime OpenImageIO::OpenImageIO)
  svolod_add_test(test_stability runtime svolod::evaluation)
  svolod_add_test(test_lod_selection scene svolod::scene)
  svolod_add_test(test_hybrid scene svolod::scene svolod_test_shapes)
  svolod_add_test(test_scene scene svolod::scene nlohmann_json::nlohmann_json
    OpenImageIO::OpenImageIO)
  svolod_add_test(test_example_city scene svolod::scene svolod::example_city
    nlohmann_json::nlohmann_json)
  target_compile_definitions(test_scene PRIVATE
    SVOLOD_SHARED_DATA="${SVOLOD_SHARED_DATA}" SVOLOD_BIN="$<TARGET_FILE:svolod>")
  add_dependencies(test_scene svolod)
  # The farm: test_farm's suites run once per engine; the Slurm one through a script that starts
  # a single-node Slurm for it (label slurm).
  add_executable(test_farm test_farm.cpp)
  target_link_libraries(test_farm PRIVATE svolod_test_support GTest::gtest_main
    nlohmann_json::nlohmann_json)
  svolod_target_warnings(test_farm)
  target_compile_definitions(test_farm PRIVATE SVOLOD_BIN="$<TARGET_FILE:svolod>")
  add_dependencies(test_farm svolod)
  add_test(NAME farm_local COMMAND test_farm --gtest_filter=*/local:FarmInput.*)
  set_tests_properties(farm_local PROPERTIES LABELS cli TIMEOUT 600)
  add_test(NAME farm_slurm
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/farm/test_farm_slurm.sh $<TARGET_FILE:test_farm>)
  set_tests_properties(farm_slurm PROPERTIES LABELS slurm TIMEOUT 600 SKIP_RETURN_CODE 77)
  svolod_add_test(test_render_memory cli nlohmann_json::nlohmann_json)
  target_compile_definitions(test_render_memory PRIVATE SVOLOD_BIN="$<TARGET_FILE:svolod>")
  add_dependencies(test_render_memory svolod)
  svolod_add_test(test_inspect_cli cli nlohmann_json::nlohmann_json)
  target_compile_definitions(test_inspect_cli PRIVATE SVOLOD_BIN="$<TARGET_FILE:svolod>")
  add_dependencies(test_inspect_cli svolod)
  if(SVOLOD_BUILD_BENCHMARKS)
    add_subdirectory(benchmarks)
  endif()
  # The README's main job, end to end: write the example file, then inspect and verify it.
  add_test(NAME pipeline_example_sphere
    COMMAND ${CMAKE_COMMAND} -DWRITER=$<TARGET_FILE:write_sphere_svo> -DSVOLOD=$<TARGET_FILE:svolod>
            -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sphere.svo -P ${CMAKE_CURRENT_SOURCE_DIR}/run_example.cmake)
  set_tests_properties(pipeline_example_sphere PROPERTIES LABELS cli TIMEOUT 300)
  # The hostile-input suite (tests/hostile/run_hostile.sh), in three parts that run side by side.
  foreach(part mutations values commands)
    add_test(NAME hostile_input_${part}
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile/run_hostile.sh $<TARGET_FILE:svolod>
              ${CMAKE_CURRENT_BINARY_DIR}/hostile_${part} ${SVOLOD_SHARED_DATA} ${part})
    set_tests_properties(hostile_input_${part} PROPERTIES LABELS cli TIMEOUT 900)
    if(SVOLOD_SANITIZE)
      # AddressSanitizer reserves terabytes of address space, so no ulimit -v; OpenImageIO 2.4's
      # TextureSystem::destroy deletes through a base of the wrong size (its bug, not ours), and
      # the libraries' leaks at exit are not what this suite is for.
      set_tests_properties(hostile_input_${part} PROPERTIES ENVIRONMENT
        "SVOLOD_HOSTILE_KB=unlimited;ASAN_OPTIONS=detect_leaks=0:new_delete_type_mismatch=0")
    endif()
  endforeach()
  # The evaluation's quick run (svolod bench --quick) and what its report must hold.
  add_test(NAME bench_quick
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_quick.sh $<TARGET_FILE:svolod>
            ${CMAKE_CURRENT_BINARY_DIR}/bench_quick)
  set_tests_properties(bench_quick PROPERTIES LABELS cli TIMEOUT 600)
  # The runtime installed and linked by a renderer's own CMake project.
  add_test(NAME pipeline_embed_runtime
    COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR} -DSOURCE=${PROJECT_SOURCE_DIR}
            -DWORK=${CMAKE_CURRENT_BINARY_DIR}/embed_runtime -DGENERATOR=${CMAKE_GENERATOR}
            -DCXX=${CMAKE_CXX_COMPILER} -DWRITER=$<TARGET_FILE:write_sphere_svo>
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_runtime.cmake)
  set_tests_properties(pipeline_embed_runtime PROPERTIES LABELS cli TIMEOUT 600)
  # Out of core: SVO files larger than a memory cgroup's limit render the same image in it.
  add_test(NAME outofcore
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/outofcore/test_outofcore.sh $<TARGET_FILE:svolod>
            $<TARGET_FILE:write_sphere_svo> ${CMAKE_CURRENT_BINARY_DIR}/outofcore)
  set_tests_properties(outofcore PROPERTIES LABELS outofcore TIMEOUT 300)
  # The farm example: the example city planned, baked as farm jobs and rendered from the store.
  add_test(NAME pipeline_farm_bake
    COMMAND env SVOLOD_OUT=${CMAKE_CURRENT_BINARY_DIR}/farm_bake WIDTH=160 HEIGHT=90
            bash ${PROJECT_SOURCE_DIR}/pipeline_examples/farm_bake.sh)
  set_tests_properties(pipeline_farm_bake PROPERTIES LABELS cli TIMEOUT 300)
  # The lambda sweep (README, the evaluation suite's tables) on a scene of its own.
  add_test(NAME pipeline_lambda_sweep
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/lambda_sweep_smoke.sh $<TARGET_FILE_DIR:svolod>
            ${CMAKE_CURRENT_BINARY_DIR}/lambda_sweep_smoke)
  set_tests_properties(pipeline_lambda_sweep PROPERTIES LABELS cli TIMEOUT 300)
endif()
