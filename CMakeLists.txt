cmake_minimum_required(VERSION 3.25)
project(vfix VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Virtual fixtures for constrained motion of surgical robots")

option(VFIX_BUILD_TESTS "Build the Catch2 tests" ${PROJECT_IS_TOP_LEVEL})
option(VFIX_BUILD_EXAMPLES "Build the examples" ${PROJECT_IS_TOP_LEVEL})
option(VFIX_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(VFIX_BUILD_TOOL "Build the vfix command-line tool" ON)
option(VFIX_PYTHON "Build the Python bindings (python/; skipped when pybind11 or numpy is missing)" ON)
option(VFIX_WARNINGS_AS_ERRORS "Treat warnings on our own targets as errors" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(urdfdom REQUIRED)
find_package(NLopt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(yaml-cpp REQUIRED)

# Warnings for our own targets only; consumers are not forced to use them.
add_library(vfix_warnings INTERFACE)
target_compile_options(vfix_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${VFIX_WARNINGS_AS_ERRORS}>:-Werror>)

# ---- the library: header-mostly, with the few compiled parts in src/ ----
file(GLOB VFIX_LIB_SOURCES CONFIGURE_DEPENDS
  src/kinematics/*.cpp src/solvers/*.cpp src/fixtures/*.cpp src/problem/*.cpp
  src/control/*.cpp src/hardware/*.cpp src/io/*.cpp src/viewer/*.cpp)
add_library(vfix ${VFIX_LIB_SOURCES})
add_library(vfix::vfix ALIAS vfix)
set_target_properties(vfix PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME vfix)
target_compile_features(vfix PUBLIC cxx_std_20)
target_include_directories(vfix PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(vfix PUBLIC Eigen3::Eigen
  PRIVATE $<BUILD_INTERFACE:vfix_warnings> urdfdom::urdfdom_model NLopt::nlopt
          nlohmann_json::nlohmann_json yaml-cpp)
include(cmake/vfix_viewer.cmake)

if(VFIX_BUILD_TOOL)
  file(GLOB VFIX_TOOL_SOURCES CONFIGURE_DEPENDS src/tool/*.cpp)
  add_executable(vfix_tool ${VFIX_TOOL_SOURCES})
  set_target_properties(vfix_tool PROPERTIES OUTPUT_NAME vfix)
  target_link_libraries(vfix_tool PRIVATE vfix vfix_warnings nlohmann_json::nlohmann_json yaml-cpp)
  target_compile_definitions(vfix_tool PRIVATE VFIX_VERSION="${PROJECT_VERSION}")
  install(TARGETS vfix_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(VFIX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(VFIX_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(VFIX_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(VFIX_PYTHON)
  add_subdirectory(python)
endif()

# ---- install and package config: find_package(vfix) ----
install(TARGETS vfix EXPORT vfixTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/vfix DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/vfix)
install(EXPORT vfixTargets NAMESPACE vfix:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vfix)
# The shipped robots and scenarios, exported to consumers as vfix_DATA_DIR.
set(VFIX_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/vfix)
configure_package_config_file(cmake/vfixConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/vfixConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vfix
  PATH_VARS VFIX_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/vfixConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/vfixConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/vfixConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/vfix)
