cmake_minimum_required(VERSION 3.18)
project(ban VERSION 0.1.0 DESCRIPTION "Motion-capture gap filling with a bi-directional attention network"
        LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BAN_BUILD_TESTS "Build the test suite" ON)
option(BAN_BUILD_EXAMPLES "Build the examples (the ban command is always built)" ON)
option(BAN_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(BAN_FUZZ "Build libFuzzer harnesses (needs clang)" OFF)
option(BAN_PYTHON "Build the Python module ban (pybind11; python/)" ON)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  set(CMAKE_C_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

# Debian's TorchConfig reports 1.13.0 for libtorch 1.13.1.
find_package(Torch 1.13 REQUIRED)
# torch's c10d Gloo backend (lib/train/distributed.cpp) needs the <gloo/...> headers.
find_path(BAN_GLOO_INCLUDE_DIR gloo/context.h)
if(NOT BAN_GLOO_INCLUDE_DIR)
  message(FATAL_ERROR "gloo headers not found: install libgloo-dev (scripts/setup.sh)")
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

set(BAN_WARNINGS -Wall -Wextra -Wpedantic)
if(BAN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

# Installed binaries find libban next to them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# ---- the libraries ----------------------------------------------------------------------------
# Two libraries in one package (docs/architecture.md):
#   ban_core  (ban::core)  error, skeleton, motion, io, masking, metrics, fill, the recovery
#                          facade and the C API. Links no LibTorch; its headers include none.
#   ban_torch (ban::torch) preprocess, dataset, nn, train, eval and the network backend that
#                          ban_core loads on first use (ban/recover/backend.hpp).
# Sources are listed by folder (one .cpp per header); the files below are the torch ones, every
# other lib/*.cpp is core. tests/scripts/test_core_torch_free.sh checks the rule.
set(BAN_TORCH_SOURCES
  lib/dataset.cpp lib/eval.cpp lib/masking_tensor.cpp lib/metrics_tensor.cpp lib/motion_tensor.cpp
  lib/preprocess.cpp lib/runtime.cpp lib/train/batch_sampler.cpp lib/train/checkpoint.cpp lib/train/distributed.cpp
  lib/train/trainer.cpp)
file(GLOB_RECURSE BAN_NN_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/lib/nn/*.cpp")
file(GLOB_RECURSE BAN_ALL_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp")
list(TRANSFORM BAN_TORCH_SOURCES PREPEND "${CMAKE_CURRENT_SOURCE_DIR}/")
list(APPEND BAN_TORCH_SOURCES ${BAN_NN_SOURCES})
set(BAN_CORE_SOURCES ${BAN_ALL_SOURCES})
list(REMOVE_ITEM BAN_CORE_SOURCES ${BAN_TORCH_SOURCES})

# Build-tree layout mirrors the installed one: libraries in lib/, share/ban/models beside it.
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
file(MAKE_DIRECTORY "${CMAKE_BINARY_DIR}/share/ban")
file(CREATE_LINK "${CMAKE_CURRENT_SOURCE_DIR}/models" "${CMAKE_BINARY_DIR}/share/ban/models" SYMBOLIC)
# share/ban relative to the library folder, as installed (no absolute path is compiled in).
file(RELATIVE_PATH BAN_DATA_RELATIVE "${CMAKE_INSTALL_FULL_LIBDIR}" "${CMAKE_INSTALL_FULL_DATADIR}/ban")
set(BAN_TORCH_SONAME "libban_torch.so.${PROJECT_VERSION_MAJOR}")

add_library(ban_core SHARED ${BAN_CORE_SOURCES})
add_library(ban::core ALIAS ban_core)
add_library(ban_torch SHARED ${BAN_TORCH_SOURCES})
add_library(ban::torch ALIAS ban_torch)
foreach(target IN ITEMS ban_core ban_torch)
  # Hidden by default: what a library exports is marked BAN_API (ban/export.hpp).
  set_target_properties(${target} PROPERTIES
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(${target} PRIVATE ${BAN_WARNINGS})
endforeach()
set_target_properties(ban_core PROPERTIES EXPORT_NAME core)
set_target_properties(ban_torch PROPERTIES EXPORT_NAME torch)
target_compile_definitions(ban_core PRIVATE
  BAN_VERSION_STRING="${PROJECT_VERSION}"
  BAN_DATA_RELATIVE="${BAN_DATA_RELATIVE}"
  BAN_TORCH_SONAME="${BAN_TORCH_SONAME}")
target_link_libraries(ban_core PRIVATE fmt::fmt Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads ${CMAKE_DL_LIBS})
target_link_libraries(ban_torch
  PUBLIC ban_core torch
  PRIVATE fmt::fmt Eigen3::Eigen nlohmann_json::nlohmann_json)
# Both, for code written before the split (ban::ban); new code links ban::core or ban::torch.
add_library(ban INTERFACE)
add_library(ban::ban ALIAS ban)
set_target_properties(ban PROPERTIES EXPORT_NAME ban)
target_link_libraries(ban INTERFACE ban_core ban_torch)

# ---- the ban command, and examples -------------------------------------------------------------
add_subdirectory(tools)
if(BAN_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(BAN_PYTHON)
  add_subdirectory(python)
endif()

# ---- tests -----------------------------------------------------------------------------------
if(BAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(BAN_FUZZ)
  add_subdirectory(fuzz)
endif()

# ---- install ---------------------------------------------------------------------------------
install(TARGETS ban_core EXPORT banCoreTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS ban_torch ban EXPORT banTorchTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/ban DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The Bandai Namco model set inherits its data's CC BY-NC 4.0 licence (non-commercial), and the OpenCap
# marker model was trained on data published without a licence (research and testing; docs/model-card.md):
# -DBAN_INSTALL_NONCOMMERCIAL_MODELS=OFF leaves both out of the installed tree.
option(BAN_INSTALL_NONCOMMERCIAL_MODELS
  "install the models not cleared for commercial use (Bandai Namco CC BY-NC, OpenCap research-only)" ON)
set(ban_model_excludes)
if(NOT BAN_INSTALL_NONCOMMERCIAL_MODELS)
  set(ban_model_excludes REGEX "-(bn22|opencap51)[.]" EXCLUDE)
endif()
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ban/models FILES_MATCHING PATTERN "*.pt" PATTERN "sr-l1-*.json"
  PATTERN "*.tsv" PATTERN "*.card.json" ${ban_model_excludes})
install(EXPORT banCoreTargets NAMESPACE ban:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ban)
install(EXPORT banTorchTargets NAMESPACE ban:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ban)
configure_package_config_file(cmake/banConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/banConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ban)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/banConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/banConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/banConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ban)
configure_file(cmake/ban.pc.in "${CMAKE_CURRENT_BINARY_DIR}/ban.pc" @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/ban.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
