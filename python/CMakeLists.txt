# The Python package `vfix`: a pybind11 extension (vfix._vfix) under a thin __init__.py, laid out
# at <build>/python/vfix/ so that `PYTHONPATH=<build>/python python3 -c "import vfix"` works from
# a build, and installed into the prefix's Python site directory. See docs/python.md.

# Sanitizer builds: the extension would need the sanitizer runtime preloaded into python3,
# so the bindings and their tests are not built there (docs/python.md says so).
if(VFIX_SANITIZED OR CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  message(STATUS "vfix: Python bindings skipped in a sanitizer build")
  return()
endif()

# The bindings take and return numpy arrays, so the interpreter must have numpy. When none is
# given (-DPython3_EXECUTABLE=...), the first python3 on PATH that imports numpy is used: a
# version manager's python3 that shadows the system one often has no numpy.
if(NOT DEFINED Python3_EXECUTABLE)
  find_program(_vfix_py_path NAMES python3 NO_CACHE)
  foreach(candidate ${_vfix_py_path} /usr/bin/python3)
    execute_process(COMMAND ${candidate} -c "import numpy" RESULT_VARIABLE _vfix_no_numpy
                    OUTPUT_QUIET ERROR_QUIET)
    if(_vfix_no_numpy EQUAL 0)
      set(Python3_EXECUTABLE ${candidate} CACHE FILEPATH "Python interpreter of the vfix bindings")
      break()
    endif()
  endforeach()
endif()
find_package(Python3 3.8 COMPONENTS Interpreter Development.Module NumPy)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG)
endif()
if(NOT Python3_FOUND OR NOT pybind11_FOUND)
  message(STATUS "vfix: Python bindings skipped (needs python3 with numpy, its headers and pybind11: "
                 "scripts/install-deps.sh installs them)")
  return()
endif()

set(VFIX_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/vfix)
file(GLOB VFIX_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(vfix_python MODULE NO_EXTRAS ${VFIX_PYTHON_SOURCES})
target_link_libraries(vfix_python PRIVATE vfix vfix_warnings)
target_compile_definitions(vfix_python PRIVATE VFIX_VERSION="${PROJECT_VERSION}")
set_target_properties(vfix_python PROPERTIES OUTPUT_NAME _vfix
  LIBRARY_OUTPUT_DIRECTORY ${VFIX_PYTHON_PACKAGE_DIR})

# The pure-Python files are copied next to the extension at build time.
file(GLOB VFIX_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/vfix/*)
foreach(f ${VFIX_PYTHON_FILES})
  get_filename_component(name ${f} NAME)
  add_custom_command(OUTPUT ${VFIX_PYTHON_PACKAGE_DIR}/${name}
    COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${VFIX_PYTHON_PACKAGE_DIR}/${name}
    DEPENDS ${f} VERBATIM)
  list(APPEND VFIX_PYTHON_COPIED ${VFIX_PYTHON_PACKAGE_DIR}/${name})
endforeach()
add_custom_target(vfix_python_files ALL DEPENDS ${VFIX_PYTHON_COPIED})
add_dependencies(vfix_python vfix_python_files)

# Install dir: the interpreter's platlib relative to its prefix (Debian: lib/python3/dist-packages),
# under CMAKE_INSTALL_PREFIX.
execute_process(COMMAND ${Python3_EXECUTABLE} -c
  "import sysconfig, os; print(os.path.relpath(sysconfig.get_path('platlib'), sysconfig.get_config_var('prefix')))"
  OUTPUT_VARIABLE _vfix_py_rel OUTPUT_STRIP_TRAILING_WHITESPACE)
if(_vfix_py_rel MATCHES "^\\.\\.")  # not under the prefix: the site-packages convention
  set(_vfix_py_rel lib/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages)
endif()
set(VFIX_PYTHON_INSTALL_DIR ${_vfix_py_rel} CACHE STRING
    "Where `vfix/` is installed, relative to CMAKE_INSTALL_PREFIX (or absolute)")
install(TARGETS vfix_python LIBRARY DESTINATION ${VFIX_PYTHON_INSTALL_DIR}/vfix)
install(FILES ${VFIX_PYTHON_FILES} DESTINATION ${VFIX_PYTHON_INSTALL_DIR}/vfix)

if(VFIX_BUILD_TESTS)
  # pytest of tests/python through ctest, against the package in the build tree.
  add_test(NAME "python: pytest" COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
           ${PROJECT_SOURCE_DIR}/tests/python WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties("python: pytest" PROPERTIES LABELS python
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};VFIX_BUILD_DIR=${PROJECT_BINARY_DIR};MPLBACKEND=Agg;\
VFIX_TOOL=$<$<TARGET_EXISTS:vfix_tool>:$<TARGET_FILE:vfix_tool>>"
    TIMEOUT 1200)
  add_test(NAME "python: install into a prefix and import from there"
    COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DWORK_DIR=${PROJECT_BINARY_DIR}/python_install_test
      -DPYTHON=${Python3_EXECUTABLE} -DPACKAGE_DIR=${VFIX_PYTHON_INSTALL_DIR} -DDATA_DIR=${CMAKE_INSTALL_DATADIR}/vfix
      -P ${CMAKE_CURRENT_SOURCE_DIR}/install_test.cmake)
  set_tests_properties("python: install into a prefix and import from there" PROPERTIES LABELS "python;packaging"
    TIMEOUT 600)
endif()
