# cmake -P script: every C++ source of the project is formatted as .clang-format says
# (CLANG_FORMAT: the clang-format binary; ROOT: the source tree).
cmake_minimum_required(VERSION 3.25)
file(GLOB_RECURSE sources LIST_DIRECTORIES false
  ${ROOT}/src/*.cpp ${ROOT}/src/*.hpp ${ROOT}/include/*.hpp ${ROOT}/tests/*.cpp ${ROOT}/tests/*.hpp
  ${ROOT}/examples/*.cpp ${ROOT}/examples/*.hpp ${ROOT}/bench/*.cpp ${ROOT}/fuzz/*.cpp ${ROOT}/fuzz/*.hpp
  ${ROOT}/python/*.cpp ${ROOT}/python/*.hpp)
execute_process(COMMAND ${CLANG_FORMAT} --dry-run -Werror --style=file ${sources}
  WORKING_DIRECTORY ${ROOT} RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "Not formatted as .clang-format says (fix: ${CLANG_FORMAT} -i FILE):\n${err}")
endif()
