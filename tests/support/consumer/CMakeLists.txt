# The consumer of an installed curiepend through its CMake package (tests/cli/cli_install.sh).
cmake_minimum_required(VERSION 3.18)
project(curiepend_consumer LANGUAGES C)
find_package(curiepend 0.1 REQUIRED)
add_executable(consumer consumer.c)
target_link_libraries(consumer PRIVATE curiepend::render curiepend::io curiepend::core)
