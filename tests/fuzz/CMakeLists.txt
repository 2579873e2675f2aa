# The reader's and the mesh importers' libFuzzer targets (clang only), and a bounded run of each
# as a test.
set(SVOLOD_FUZZ_SECONDS 60 CACHE STRING "How long the fuzz test runs")
add_executable(make_fuzz_seeds make_fuzz_seeds.cpp)
target_link_libraries(make_fuzz_seeds PRIVATE svolod_test_support)
add_executable(fuzz_reader fuzz_reader.cpp)
target_compile_options(fuzz_reader PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_reader PRIVATE -fsanitize=fuzzer)
target_link_libraries(fuzz_reader PRIVATE svolod::format)
add_test(NAME fuzz_reader_seeds COMMAND make_fuzz_seeds ${CMAKE_CURRENT_BINARY_DIR}/corpus)
add_test(NAME fuzz_reader_bounded
  COMMAND fuzz_reader -max_total_time=${SVOLOD_FUZZ_SECONDS} -timeout=10 -rss_limit_mb=2048
          -print_final_stats=1 ${CMAKE_CURRENT_BINARY_DIR}/corpus)
set_tests_properties(fuzz_reader_seeds PROPERTIES FIXTURES_SETUP fuzz_corpus LABELS fuzz)
set_tests_properties(fuzz_reader_bounded PROPERTIES FIXTURES_REQUIRED fuzz_corpus LABELS fuzz
  TIMEOUT 600)

# One importer target per format, each seeded with small valid files (make_import_seeds.sh, and
# the small files of ../shared/data), and a bounded, reproducible run of each (a fixed seed and
# count). Debian's Draco 1.5.5 sizes its tables from the stream's counts before reading what
# they count; the importer bounds those counts by the file's size first (import_draco.cpp), which
# is what lets the Draco target run under the malloc limit.
set(SVOLOD_FUZZ_IMPORT_RUNS 6000 CACHE STRING "Inputs each importer fuzz test runs")
add_test(NAME fuzz_import_seeds
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make_import_seeds.sh ${CMAKE_CURRENT_BINARY_DIR}/import
          ${PROJECT_SOURCE_DIR}/../shared/data)
set_tests_properties(fuzz_import_seeds PROPERTIES FIXTURES_SETUP fuzz_import_corpus LABELS fuzz)
foreach(format obj ply off stl gltf drc)
  add_executable(fuzz_import_${format} fuzz_import.cpp)
  target_compile_definitions(fuzz_import_${format} PRIVATE SVOLOD_FUZZ_EXTENSION=".${format}")
  target_compile_options(fuzz_import_${format} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_import_${format} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_import_${format} PRIVATE svolod::baker)
  add_test(NAME fuzz_import_${format}_bounded
    COMMAND fuzz_import_${format} -seed=1 -runs=${SVOLOD_FUZZ_IMPORT_RUNS} -timeout=10
            -rss_limit_mb=2048 -malloc_limit_mb=1024 -max_len=65536 -print_final_stats=1
            ${CMAKE_CURRENT_BINARY_DIR}/import/${format})
  set_tests_properties(fuzz_import_${format}_bounded PROPERTIES
    FIXTURES_REQUIRED fuzz_import_corpus LABELS fuzz TIMEOUT 600
    ENVIRONMENT "ASAN_OPTIONS=detect_leaks=0")
endforeach()
