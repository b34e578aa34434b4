# A consumer of the installed libban that uses only the torch-free facade: find_package(ban)
# must give ban::core without LibTorch's CMake files (the test configures this project with
# find_package(Torch) disabled), and the network backend loads at run time.
cmake_minimum_required(VERSION 3.18)
project(ban_core_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(ban 0.1 REQUIRED)
if(TARGET ban::torch OR TARGET torch)
  message(FATAL_ERROR "find_package(ban) without components must not bring in LibTorch")
endif()
add_executable(core_consumer main.cpp)
target_link_libraries(core_consumer PRIVATE ban::core)
