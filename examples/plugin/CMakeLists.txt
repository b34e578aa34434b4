# A small pipeline plugin built against an installed libban: a node that takes a clip, fills
# its gaps through the ban::GapFiller interface and reports what it filled. Its unit tests
# inject a fake filler, so they need no model; the plugin links only the torch-free ban::core.
cmake_minimum_required(VERSION 3.18)
project(ban_gap_fill_plugin LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(ban 0.1 REQUIRED)
find_package(Catch2 2 REQUIRED)

add_library(gap_fill_node STATIC gap_fill_node.cpp)
target_link_libraries(gap_fill_node PUBLIC ban::core)
target_compile_options(gap_fill_node PRIVATE -Wall -Wextra -Wpedantic)

add_executable(fill_node main.cpp)
target_link_libraries(fill_node PRIVATE gap_fill_node)

enable_testing()
add_executable(test_gap_fill_node test_gap_fill_node.cpp)
target_link_libraries(test_gap_fill_node PRIVATE gap_fill_node Catch2::Catch2)
add_test(NAME test_gap_fill_node COMMAND test_gap_fill_node)
