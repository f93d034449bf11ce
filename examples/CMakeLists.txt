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
    add_test(NAME "example: ${name}" COMMAND vfix_example_${name}
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
endif()
