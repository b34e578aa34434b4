# The `ban` command (tools/ban/): one file per subcommand.
#   ban                 the executable, linked to libban_core only: info, convert, corrupt,
#                       score, strip and recover start without LibTorch.
#   ban-torch-commands  a module the executable loads for train, eval, bench, bench-recover,
#                       doctor and dictionary (tools/ban/torch/), linked to libban_torch.
set(BAN_TOOL_DIR "${CMAKE_CURRENT_SOURCE_DIR}/ban")
file(GLOB BAN_TOOL_SOURCES CONFIGURE_DEPENDS "${BAN_TOOL_DIR}/*.cpp")
file(GLOB BAN_TOOL_TORCH_SOURCES CONFIGURE_DEPENDS "${BAN_TOOL_DIR}/torch/*.cpp")
file(RELATIVE_PATH BAN_TOOL_MODULE_RELATIVE "${CMAKE_INSTALL_FULL_BINDIR}" "${CMAKE_INSTALL_FULL_LIBDIR}/ban")

add_executable(ban_cli ${BAN_TOOL_SOURCES})
set_target_properties(ban_cli PROPERTIES
  OUTPUT_NAME ban
  RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
target_compile_options(ban_cli PRIVATE ${BAN_WARNINGS})
target_compile_definitions(ban_cli PRIVATE BAN_TOOL_MODULE_RELATIVE="${BAN_TOOL_MODULE_RELATIVE}")
target_link_libraries(ban_cli PRIVATE ban::core fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
install(TARGETS ban_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_library(ban_torch_commands MODULE ${BAN_TOOL_TORCH_SOURCES}
  "${BAN_TOOL_DIR}/common.cpp" "${BAN_TOOL_DIR}/torch_commands.cpp" "${BAN_TOOL_DIR}/huge_pages.cpp")
set_target_properties(ban_torch_commands PROPERTIES
  OUTPUT_NAME ban-torch-commands
  PREFIX ""
  LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib/ban"
  INSTALL_RPATH "$ORIGIN/..")
target_compile_options(ban_torch_commands PRIVATE ${BAN_WARNINGS})
target_compile_definitions(ban_torch_commands PRIVATE BAN_TOOL_MODULE_RELATIVE="${BAN_TOOL_MODULE_RELATIVE}")
target_link_libraries(ban_torch_commands PRIVATE ban::torch fmt::fmt CLI11::CLI11 nlohmann_json::nlohmann_json)
add_dependencies(ban_cli ban_torch_commands)
install(TARGETS ban_torch_commands LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/ban)
