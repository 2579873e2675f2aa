# The runtime as a library a renderer links: installs the build into a fresh prefix, builds
# pipeline_examples/embed_runtime against it as a project of its own (find_package(svolod)), and
# runs it on the sphere example's file. Every step must succeed.
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${ARGN}\nfailed (${rc}):\n${out}\n${err}")
  endif()
  message("${out}")
endfunction()

file(REMOVE_RECURSE ${WORK})
run(${CMAKE_COMMAND} --install ${BUILD} --prefix ${WORK}/prefix)
foreach(file lib/cmake/svolod/svolodConfig.cmake include/svolod/runtime/svo_object.h
             include/svolod/format/reader.h include/svolod/baker/bake.h)
  if(NOT EXISTS ${WORK}/prefix/${file})
    message(FATAL_ERROR "not installed: ${file}")
  endif()
endforeach()
run(${CMAKE_COMMAND} -S ${SOURCE}/pipeline_examples/embed_runtime -B ${WORK}/build
    -G ${GENERATOR} -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX}
    -DCMAKE_PREFIX_PATH=${WORK}/prefix)
run(${CMAKE_COMMAND} --build ${WORK}/build)
run(${WRITER} ${WORK}/sphere.svo --vres 64)
run(${WORK}/build/embed_runtime ${WORK}/sphere.svo)
file(REMOVE_RECURSE ${WORK})
