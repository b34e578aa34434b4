# A small project that uses an installed libban through find_package(ban).
cmake_minimum_required(VERSION 3.18)
project(ban_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ban 0.1 REQUIRED COMPONENTS torch)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE ban::ban)
