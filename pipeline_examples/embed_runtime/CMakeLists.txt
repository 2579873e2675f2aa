# A renderer's own CMake project consuming an installed svolod:
#   cmake -S pipeline_examples/embed_runtime -B B -DCMAKE_PREFIX_PATH=PREFIX && cmake --build B
#   B/embed_runtime FILE.svo
cmake_minimum_required(VERSION 3.25)
project(embed_runtime LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(svolod REQUIRED COMPONENTS runtime)
find_package(embree 3 REQUIRED)  # the renderer's own Embree scene

add_executable(embed_runtime embed_runtime.cpp)
target_link_libraries(embed_runtime PRIVATE svolod::runtime embree)
