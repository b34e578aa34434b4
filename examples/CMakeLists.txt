# Single-file examples (examples/<name>.cpp) build as bin/<name>.
file(GLOB BAN_EXAMPLE_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(src IN LISTS BAN_EXAMPLE_SOURCES)
  get_filename_component(name "${src}" NAME_WE)
  add_executable(${name} "${src}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
  target_compile_options(${name} PRIVATE ${BAN_WARNINGS})
  target_link_libraries(${name} PRIVATE ban::ban fmt::fmt CLI11::CLI11)
endforeach()
