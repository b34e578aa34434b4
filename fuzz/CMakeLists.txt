# libFuzzer harnesses for libban's readers (docs/dev/fuzzing.md). Needs clang (libFuzzer).
#
# Works two ways:
#   * standalone (what scripts/fuzz.sh does): CC=clang CXX=clang++ cmake -S fuzz -B build-fuzz
#     builds only the harnesses, compiling the torch-free reader sources directly with
#     -fsanitize=fuzzer-no-link,address,undefined (no LibTorch, seconds to build);
#   * from the top level with -DBAN_FUZZ=ON (the whole project must then be built with clang).
# The typed model-file loader (load_checkpoint_bytes) links LibTorch and is not fuzzed here: it
# is swept by tests/test_checkpoint_hostile.cpp instead (docs/dev/fuzzing.md says why).
cmake_minimum_required(VERSION 3.18)
if(NOT DEFINED PROJECT_NAME)
  project(ban_fuzz LANGUAGES C CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_CXX_EXTENSIONS OFF)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
  endif()
  find_program(CCACHE_PROGRAM ccache)
  if(CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
  endif()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzz harnesses need clang (libFuzzer): configure with CC=clang CXX=clang++")
endif()

get_filename_component(BAN_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
set(BAN_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g)

# The torch-free sources the readers and the model-file container need.
set(BAN_FUZZ_CORE_SOURCES
  ${BAN_ROOT}/lib/error.cpp
  ${BAN_ROOT}/lib/skeleton.cpp
  ${BAN_ROOT}/lib/motion.cpp
  ${BAN_ROOT}/lib/io/text.cpp
  ${BAN_ROOT}/lib/io/asf_amc.cpp
  ${BAN_ROOT}/lib/io/asf_kinematics.cpp
  ${BAN_ROOT}/lib/io/bvh.cpp
  ${BAN_ROOT}/lib/io/csv.cpp
  ${BAN_ROOT}/lib/io/trc.cpp
  ${BAN_ROOT}/lib/io/c3d/processor.cpp
  ${BAN_ROOT}/lib/io/c3d/header.cpp
  ${BAN_ROOT}/lib/io/c3d/parameters.cpp
  ${BAN_ROOT}/lib/io/c3d/data.cpp
  ${BAN_ROOT}/lib/io/c3d/file.cpp
  ${BAN_ROOT}/lib/util/atomic_file.cpp
  ${BAN_ROOT}/lib/train/checkpoint_file.cpp)
add_library(ban_fuzz_core STATIC ${BAN_FUZZ_CORE_SOURCES})
target_include_directories(ban_fuzz_core PUBLIC ${BAN_ROOT}/include)
target_compile_options(ban_fuzz_core PUBLIC ${BAN_FUZZ_FLAGS} PRIVATE -fsanitize=fuzzer-no-link)

foreach(reader asf amc bvh csv c3d trc checkpoint_file)
  add_executable(fuzz_${reader} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${reader}.cpp)
  target_link_libraries(fuzz_${reader} PRIVATE ban_fuzz_core)
  target_compile_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer,address,undefined)
endforeach()
# The AMC harness parses against this fixed small skeleton (BAN_FUZZ_ASF overrides it at run time).
target_compile_definitions(fuzz_amc PRIVATE BAN_FUZZ_DEFAULT_ASF="${BAN_ROOT}/tests/data/io/tiny.asf")
