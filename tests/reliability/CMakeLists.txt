# Reliability layer: the property runner executable and its engine, shared with the
# Catch2 binary vfix_tests_reliability (created by the layer loop in ../CMakeLists.txt from
# reliability/*.cpp). Included from ../CMakeLists.txt after that loop.
add_library(vfix_property STATIC property/property.cpp property/checker.cpp property/case_generation.cpp
  property/hold_causes.cpp)
target_include_directories(vfix_property PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/property)
target_link_libraries(vfix_property PUBLIC vfix PRIVATE vfix_warnings)

add_executable(vfix_property_runner property/property_runner.cpp)
target_link_libraries(vfix_property_runner PRIVATE vfix_property vfix_warnings)
target_compile_definitions(vfix_property_runner PRIVATE VFIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(TARGET vfix_tests_reliability)
  target_link_libraries(vfix_tests_reliability PRIVATE vfix_property)
  target_compile_definitions(vfix_tests_reliability PRIVATE
    VFIX_PROPERTY_RUNNER_PATH="$<TARGET_FILE:vfix_property_runner>")
  add_dependencies(vfix_tests_reliability vfix_property_runner)
endif()
