# Every examples/NN_topic.cpp is one executable, vfix_example_NN_topic. CI runs them.
file(GLOB example_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${example_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(vfix_example_${name} ${src})
  target_link_libraries(vfix_example_${name} PRIVATE vfix vfix_warnings)
  # VFIX_DATA_DIR: the shipped robots, as an installed package's vfix_DATA_DIR gives them.
  target_compile_definitions(vfix_example_${name} PRIVATE VFIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             VFIX_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
endforeach()

# The examples are documentation: the test suite runs each one (exit 0 = its checks held).
if(VFIX_BUILD_TESTS)
  foreach(src ${example_sources})
    get_filename_component(name ${src} NAME_WE)
    if(name STREQUAL "08_controller_process")
      continue()  # reads stdin: below, with a bounded stream
    endif()
    add_test(NAME "example: ${name}" COMMAND vfix_example_${name}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
  # 0.5 s of tip increments from a "master" on stdin, then silence: motion, then the watchdog's hold.
  add_test(NAME "example: 08_controller_process"
           COMMAND sh -c "awk 'BEGIN { for (i = 0; i < 500; i++) print 2e-6, 0, -4e-6 }' | \"$<TARGET_FILE:vfix_example_08_controller_process>\""
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()
