# A project outside nerp that plans from two camera frames with the installed nerp package:
#   cmake -S examples/plan_from_frames -B build-example -DCMAKE_PREFIX_PATH=<nerp's prefix>
#   cmake --build build-example && build-example/plan_from_frames MODEL COLLISION CONFIG CURRENT TARGET
# C as well as C++: Debian's PCL config (found by nerp's, for nerp::graph) needs it.
cmake_minimum_required(VERSION 3.20)
project(plan_from_frames LANGUAGES C CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(nerp 0.1 REQUIRED)
add_executable(plan_from_frames main.cpp)
target_link_libraries(plan_from_frames PRIVATE nerp::plan)
