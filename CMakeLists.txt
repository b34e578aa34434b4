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
option(BAN_BUILD_EXAMPLES "Build the CLI and examples" ON)
option(BAN_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(BAN_FUZZ "Build libFuzzer harnesses (needs clang)" OFF)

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
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

set(BAN_WARNINGS -Wall -Wextra -Wpedantic)
if(BAN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-omit-frame-pointer -fno-sanitize-recover=undefined,float-cast-overflow)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()

# Installed binaries find libban next to them.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

# ---- the library ------------------------------------------------------------------------------
# Sources are listed by folder (one .cpp per header); the folders show the data path.
file(GLOB_RECURSE BAN_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/lib/*.cpp")
add_library(ban SHARED ${BAN_SOURCES})
add_library(ban::ban ALIAS ban)
set_target_properties(ban PROPERTIES
  VERSION ${PROJECT_VERSION}
  SOVERSION ${PROJECT_VERSION_MAJOR}
  EXPORT_NAME ban)
target_include_directories(ban PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(ban PRIVATE ${BAN_WARNINGS})
target_compile_definitions(ban PRIVATE
  BAN_VERSION_STRING="${PROJECT_VERSION}"
  BAN_INSTALL_DATADIR="${CMAKE_INSTALL_FULL_DATADIR}/ban"
  BAN_SOURCE_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")
target_link_libraries(ban
  PUBLIC torch
  PRIVATE fmt::fmt Eigen3::Eigen nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})

# ---- CLI and examples ------------------------------------------------------------------------
if(BAN_BUILD_EXAMPLES)
  add_subdirectory(examples)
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
install(TARGETS ban EXPORT banTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/ban DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/ban/models FILES_MATCHING PATTERN "*.pt" PATTERN "sr-l1-*.json")
install(EXPORT banTargets NAMESPACE ban:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ban)
configure_package_config_file(cmake/banConfig.cmake.in "${CMAKE_CURRENT_BINARY_DIR}/banConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ban)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/banConfigVersion.cmake"
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/banConfig.cmake" "${CMAKE_CURRENT_BINARY_DIR}/banConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ban)
configure_file(cmake/ban.pc.in "${CMAKE_CURRENT_BINARY_DIR}/ban.pc" @ONLY)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/ban.pc" DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
