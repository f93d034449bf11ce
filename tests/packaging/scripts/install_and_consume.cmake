# cmake -P script: install VFIX_BUILD_DIR to WORK_DIR/prefix, build CONSUMER_SOURCE against it,
# run the consumer on the installed retinal_robot.urdf and check what it prints; then build the
# README's tutorial (the C++ block between <!-- tutorial:begin --> and <!-- tutorial:end --> of
# README) against the same installed package and run it (exit 0: its checks held).
cmake_minimum_required(VERSION 3.25)
foreach(v VFIX_BUILD_DIR WORK_DIR CONSUMER_SOURCE README)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "install_and_consume.cmake: -D${v}=... is required")
  endif()
endforeach()
set(prefix ${WORK_DIR}/prefix)
set(source ${WORK_DIR}/consumer-source)
set(build ${WORK_DIR}/consumer-build)
file(REMOVE_RECURSE ${prefix} ${source} ${build})

include(${CMAKE_CURRENT_LIST_DIR}/readme_tutorial.cmake)
read_readme_tutorial(${README} tutorial)
file(COPY ${CONSUMER_SOURCE}/ DESTINATION ${source})
file(WRITE ${source}/readme_tutorial.cpp "${tutorial}")

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

set(config_args)
if(VFIX_CONFIG)
  set(config_args --config ${VFIX_CONFIG})
endif()
run("cmake --install" ${CMAKE_COMMAND} --install ${VFIX_BUILD_DIR} --prefix ${prefix} ${config_args})
foreach(f include/vfix/vfix.hpp share/vfix/urdf/retinal_robot.urdf)
  if(NOT EXISTS ${prefix}/${f})
    message(FATAL_ERROR "not installed: ${prefix}/${f}")
  endif()
endforeach()

set(compiler_args)
if(CXX_COMPILER)
  set(compiler_args -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
endif()
# The build's own flags (a sanitizer build's library needs its runtime in the consumer too).
if(CONSUMER_CXX_FLAGS)
  list(APPEND compiler_args "-DCMAKE_CXX_FLAGS=${CONSUMER_CXX_FLAGS}")
endif()
# Only the temporary prefix is added to the search path: the consumer must not find the build tree.
run("configuring the consumer" ${CMAKE_COMMAND} -S ${source} -B ${build}
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON
    ${compiler_args})
run("building the consumer" ${CMAKE_COMMAND} --build ${build} -j2)
run("running the consumer" ${build}/vfix_consumer ${prefix}/share/vfix/urdf/retinal_robot.urdf tool_tip)
message(STATUS "consumer output:\n${last_output}")
# At q = 0 the retinal robot's tool tip is at (0, -0.699, -0.015) in base_link.
if(NOT last_output MATCHES "tool_tip position 0(\\.0+)? -0\\.699(0+)? -0\\.015(0+)?")
  message(FATAL_ERROR "unexpected consumer output:\n${last_output}")
endif()
run("running the README's tutorial" ${build}/vfix_readme_tutorial)
message(STATUS "tutorial output:\n${last_output}")
file(REMOVE_RECURSE ${WORK_DIR})
