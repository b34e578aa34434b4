# The Python module `ban` (pybind11): a package folder <build>/python/ban holding __init__.py and
# the extension module ban._core, linked to the torch-free core: `import ban` loads no LibTorch;
# a network method loads libban's network backend on first use, as the C++ facade does.
#
# Import it from the build tree with PYTHONPATH=<build>/python; `cmake --install` puts the
# package into the Python's dist-packages (Debian) or site-packages folder under the prefix.

# Debian's own Python (the one Blender 3.4, python3-numpy and python3-pytest use) unless
# -DPython3_EXECUTABLE says otherwise: a python3 earlier on PATH (pyenv) would not see them.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python3 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)
# pybind11 adds -flto unless this is defined: the library is not built with LTO either, and the
# LTO link of the modules only adds time.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)

# What the module links: one variable (the torch-free core only).
set(BAN_PY_LINK ban::core)

set(BAN_PY_PACKAGE_DIR "${CMAKE_CURRENT_BINARY_DIR}/ban")

pybind11_add_module(ban_py_core MODULE src/module.cpp src/motion.cpp src/errors.cpp src/methods.cpp src/damage.cpp)
set_target_properties(ban_py_core PROPERTIES OUTPUT_NAME _core)
target_link_libraries(ban_py_core PRIVATE ${BAN_PY_LINK})

# Installed: <prefix>/lib/pythonX.Y/{dist,site}-packages/ban/_core.so finds libban in <prefix>/lib.
execute_process(
  COMMAND "${Python3_EXECUTABLE}" -c
    "import sys, sysconfig; v='%d.%d' % sys.version_info[:2]; debian = sysconfig.get_default_scheme() == 'posix_local'; print('lib/python%s/%s' % (v, 'dist-packages' if debian else 'site-packages'))"
  OUTPUT_VARIABLE BAN_PY_DEFAULT_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE)
set(BAN_PYTHON_INSTALL_DIR "${BAN_PY_DEFAULT_INSTALL_DIR}" CACHE STRING
    "Where `cmake --install` puts the ban package, relative to the prefix")
file(RELATIVE_PATH BAN_PY_RPATH "/prefix/${BAN_PYTHON_INSTALL_DIR}/ban" "/prefix/${CMAKE_INSTALL_LIBDIR}")

target_compile_options(ban_py_core PRIVATE ${BAN_WARNINGS})
set_target_properties(ban_py_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY "${BAN_PY_PACKAGE_DIR}"
  INSTALL_RPATH "$ORIGIN/${BAN_PY_RPATH}")

# The pure-Python part, copied next to the extensions at build time.
set(BAN_PY_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/ban/__init__.py")
add_custom_command(
  OUTPUT "${BAN_PY_PACKAGE_DIR}/__init__.py"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${BAN_PY_PACKAGE_DIR}"
  COMMAND ${CMAKE_COMMAND} -E copy ${BAN_PY_SOURCES} "${BAN_PY_PACKAGE_DIR}/"
  DEPENDS ${BAN_PY_SOURCES}
  COMMENT "Copying the ban Python package")
add_custom_target(ban_py ALL DEPENDS "${BAN_PY_PACKAGE_DIR}/__init__.py" ban_py_core)

install(TARGETS ban_py_core LIBRARY DESTINATION "${BAN_PYTHON_INSTALL_DIR}/ban")
install(FILES ${BAN_PY_SOURCES} DESTINATION "${BAN_PYTHON_INSTALL_DIR}/ban")

# For tests/CMakeLists.txt.
set(BAN_PYTHON_EXECUTABLE "${Python3_EXECUTABLE}" PARENT_SCOPE)
set(BAN_PYTHON_BUILD_DIR "${CMAKE_CURRENT_BINARY_DIR}" PARENT_SCOPE)
