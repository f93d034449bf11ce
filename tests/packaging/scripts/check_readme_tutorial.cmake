# cmake -P script: the README's tutorial (readme_tutorial.cmake) is, byte for byte, EXAMPLE,
# which the examples build compiles and the suite runs.
cmake_minimum_required(VERSION 3.25)
include(${CMAKE_CURRENT_LIST_DIR}/readme_tutorial.cmake)
read_readme_tutorial(${README} tutorial)
file(READ ${EXAMPLE} example)
if(NOT tutorial STREQUAL example)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/readme_tutorial.cpp "${tutorial}")
  message(FATAL_ERROR "The README's tutorial differs from ${EXAMPLE}; compare it with "
                      "${CMAKE_CURRENT_BINARY_DIR}/readme_tutorial.cpp and make them one.")
endif()
