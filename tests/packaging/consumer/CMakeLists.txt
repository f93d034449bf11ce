# A tiny project that uses an installed vfix, as a user would (tests/packaging/packaging.cmake).
cmake_minimum_required(VERSION 3.25)
project(vfix_consumer LANGUAGES CXX)
find_package(vfix 0.1 REQUIRED)
add_executable(vfix_consumer main.cpp)
target_link_libraries(vfix_consumer PRIVATE vfix::vfix)

# The README's tutorial, extracted by the packaging test; it finds the shipped robots through
# the installed data directory that the package exports.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/readme_tutorial.cpp)
  add_executable(vfix_readme_tutorial readme_tutorial.cpp)
  target_link_libraries(vfix_readme_tutorial PRIVATE vfix::vfix)
  target_compile_definitions(vfix_readme_tutorial PRIVATE VFIX_DATA_DIR="${vfix_DATA_DIR}")
endif()
