# A downstream project: builds against an installed jounce through its CMake package.
#   cmake -S examples -B build-example -DCMAKE_PREFIX_PATH=/where/jounce/is/installed
cmake_minimum_required(VERSION 3.18)
project(jounce_example LANGUAGES C)
find_package(jounce 0.1 REQUIRED)
add_executable(seat_suspension seat_suspension.c)
set_target_properties(seat_suspension PROPERTIES C_STANDARD 11)
target_link_libraries(seat_suspension PRIVATE jounce::jounce m)
