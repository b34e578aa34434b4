find_package(Catch2 2 REQUIRED)

# Tests find the real data through BAN_DATA_DIR; when unset they use ../shared/data next to the
# source tree (the layout CI uses).
if(DEFINED ENV{BAN_DATA_DIR})
  set(BAN_TEST_DATA_DIR "$ENV{BAN_DATA_DIR}")
else()
  get_filename_component(BAN_TEST_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" ABSOLUTE)
endif()

add_library(ban_test_main OBJECT support/catch_main.cpp support/test_data.cpp)
target_link_libraries(ban_test_main PUBLIC Catch2::Catch2 ban::ban)
target_compile_definitions(ban_test_main PRIVATE
  BAN_TEST_DEFAULT_DATA_DIR="${BAN_TEST_DATA_DIR}"
  BAN_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  BAN_TEST_BINARY_DIR="${CMAKE_BINARY_DIR}")

# One executable per test file, so a slow or broken area does not hold up the others.
file(GLOB BAN_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
foreach(src IN LISTS BAN_TEST_SOURCES)
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}" $<TARGET_OBJECTS:ban_test_main>)
  target_compile_options(${name} PRIVATE ${BAN_WARNINGS})
  target_include_directories(${name} PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE ban::ban Catch2::Catch2 fmt::fmt nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE
    BAN_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
    BAN_TEST_BINARY_DIR="${CMAKE_BINARY_DIR}"
    BAN_CLI_PATH="$<TARGET_FILE:ban_cli>")
  add_test(NAME ${name} COMMAND ${name} --reporter compact)
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1")
endforeach()

# The lasso kernels are private to lib/ and take Eigen matrices.
target_link_libraries(test_fill_lasso PRIVATE Eigen3::Eigen)
target_link_libraries(test_fill_lasso_path PRIVATE Eigen3::Eigen)

# Shell-level tests (CLI behaviour, install + find_package consumer).
file(GLOB BAN_SCRIPT_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/scripts/test_*.sh")
foreach(script IN LISTS BAN_SCRIPT_TESTS)
  get_filename_component(name "${script}" NAME_WE)
  add_test(NAME ${name} COMMAND bash "${script}")
  set_tests_properties(${name} PROPERTIES ENVIRONMENT
    "BAN_SOURCE_DIR=${CMAKE_SOURCE_DIR};BAN_BINARY_DIR=${CMAKE_BINARY_DIR};BAN_CLI=$<TARGET_FILE:ban_cli>;BAN_DATA_DIR=${BAN_TEST_DATA_DIR}")
endforeach()

# A small untrained model for the facade / C API tests (a fixture, made at test time).
add_executable(make_test_model tools/make_test_model.cpp)
target_link_libraries(make_test_model PRIVATE ban::ban)
set(BAN_TEST_MODEL "${CMAKE_BINARY_DIR}/test-scratch/test-model.pt")
add_test(NAME make_test_model COMMAND ${CMAKE_COMMAND} -E env sh -c
  "mkdir -p '${CMAKE_BINARY_DIR}/test-scratch' && '$<TARGET_FILE:make_test_model>' '${BAN_TEST_MODEL}'")
set_tests_properties(make_test_model PROPERTIES FIXTURES_SETUP test_model)

# The C API from a C program.
add_executable(test_c_api c_api/test_c_api.c)
set_target_properties(test_c_api PROPERTIES LINKER_LANGUAGE CXX C_STANDARD 99)
target_compile_options(test_c_api PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(test_c_api PRIVATE ban::ban m)
add_test(NAME test_c_api COMMAND test_c_api "${BAN_TEST_MODEL}")
set_tests_properties(test_c_api PROPERTIES FIXTURES_REQUIRED test_model)
set_tests_properties(test_recover PROPERTIES FIXTURES_REQUIRED test_model
  ENVIRONMENT "OMP_NUM_THREADS=1;BAN_TEST_MODEL=${BAN_TEST_MODEL}")

# The Python module (python/): one pytest run per tests/python/test_*.py, and the Blender add-on
# (blender/) headless. The Blender test exits 77 (skipped) only when no `blender` is installed.
if(BAN_PYTHON)
  set(BAN_PY_TEST_ENV
    "PYTHONPATH=${BAN_PYTHON_BUILD_DIR}" "PYTHONDONTWRITEBYTECODE=1" "OMP_NUM_THREADS=1"
    "BAN_CLI=$<TARGET_FILE:ban_cli>" "BAN_DATA_DIR=${BAN_TEST_DATA_DIR}" "BAN_EXPECTED_VERSION=${PROJECT_VERSION}"
    "BAN_BINARY_DIR=${CMAKE_BINARY_DIR}" "BAN_PYTHON_INSTALL_DIR=${BAN_PYTHON_INSTALL_DIR}")
  file(GLOB BAN_PY_TESTS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py")
  foreach(test IN LISTS BAN_PY_TESTS)
    get_filename_component(name "${test}" NAME_WE)
    add_test(NAME python_${name} COMMAND "${BAN_PYTHON_EXECUTABLE}" -m pytest -q -s -p no:cacheprovider "${test}")
    set_tests_properties(python_${name} PROPERTIES ENVIRONMENT "${BAN_PY_TEST_ENV}")
  endforeach()
  add_test(NAME blender_ban_blender COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/blender/run.sh")
  set_tests_properties(blender_ban_blender PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 ENVIRONMENT
    "${BAN_PY_TEST_ENV};BAN_SOURCE_DIR=${CMAKE_SOURCE_DIR};BAN_TEST_OUTPUT_DIR=${CMAKE_BINARY_DIR}/test-scratch/blender")
endif()
