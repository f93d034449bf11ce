find_package(Catch2 2 REQUIRED)
find_package(Threads REQUIRED)
include(Catch)

option(VFIX_SANITIZED "Sanitizer build: do not replace operator new (alloc tests skip)" OFF)

# Shared test support: Catch2's main, the counting operator new, seeds from the command line.
add_library(vfix_test_support STATIC support/main.cpp support/alloc_counter.cpp)
target_include_directories(vfix_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vfix_test_support PUBLIC vfix Catch2::Catch2)
target_compile_definitions(vfix_test_support PUBLIC
  VFIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  VFIX_TOOL_PATH="$<$<TARGET_EXISTS:vfix_tool>:$<TARGET_FILE:vfix_tool>>"
  $<$<BOOL:${VFIX_SANITIZED}>:VFIX_SANITIZED=1>)

# One test binary per layer (tests/<layer>/*.cpp), so that the layers build independently.
foreach(layer kinematics solvers fixtures problem control tool reliability)
  file(GLOB layer_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${layer}/*.cpp)
  if(layer_sources)
    add_executable(vfix_tests_${layer} ${layer_sources})
    target_link_libraries(vfix_tests_${layer} PRIVATE vfix_test_support vfix_warnings
      NLopt::nlopt nlohmann_json::nlohmann_json yaml-cpp)
    if(TARGET vfix_tool)
      add_dependencies(vfix_tests_${layer} vfix_tool)
    endif()
    # A name that selects nothing (a ";" splits it as a CMake list) must fail, not pass empty.
    catch_discover_tests(vfix_tests_${layer} TEST_PREFIX "${layer}: "
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
      EXTRA_ARGS --warn NoTests)
  endif()
endforeach()

# The lock-free mailbox and ring, the wall-clock loop and the input hand-over (header-only) on
# their own, for the ThreadSanitizer
# build (scripts/ci-tsan.sh); the same files also run in vfix_tests_control. Built from the few
# library sources they use rather than against the whole library, so that the instrumented
# build stays short.
file(GLOB realtime_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/control/test_mailbox*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/control/test_realtime*.cpp)
set(realtime_lib control/realtime_loop.cpp control/telemetry.cpp hardware/driver.cpp
  hardware/loopback_driver.cpp kinematics/names.cpp kinematics/robot_model.cpp)
list(TRANSFORM realtime_lib PREPEND ${PROJECT_SOURCE_DIR}/src/)
add_executable(vfix_tests_realtime EXCLUDE_FROM_ALL ${realtime_sources} ${realtime_lib}
  support/main.cpp support/alloc_counter.cpp)
target_include_directories(vfix_tests_realtime PRIVATE ${PROJECT_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(vfix_tests_realtime PRIVATE cxx_std_20)
target_compile_definitions(vfix_tests_realtime PRIVATE $<$<BOOL:${VFIX_SANITIZED}>:VFIX_SANITIZED=1>)
target_link_libraries(vfix_tests_realtime PRIVATE Eigen3::Eigen Catch2::Catch2 Threads::Threads vfix_warnings)

# Reliability: the property runner, and the fuzz targets behind VFIX_BUILD_FUZZ.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/reliability/CMakeLists.txt)
  add_subdirectory(reliability)
endif()
add_subdirectory(viewer)
option(VFIX_BUILD_FUZZ "Build the libFuzzer targets (clang only; see fuzz/CMakeLists.txt)" OFF)
if(VFIX_BUILD_FUZZ AND EXISTS ${PROJECT_SOURCE_DIR}/fuzz/CMakeLists.txt)
  add_subdirectory(${PROJECT_SOURCE_DIR}/fuzz ${PROJECT_BINARY_DIR}/fuzz)
endif()

file(GLOB packaging_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/packaging/*.cmake)
foreach(t ${packaging_tests})
  include(${t})
endforeach()

# Style: the sources as .clang-format formats them (registered where clang-format 14 exists;
# scripts/install-deps.sh installs it). Other clang-format versions format a little differently.
find_program(VFIX_CLANG_FORMAT NAMES clang-format-14)
if(VFIX_CLANG_FORMAT)
  add_test(NAME "style: the C++ sources are formatted as .clang-format says"
    COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${VFIX_CLANG_FORMAT} -DROOT=${PROJECT_SOURCE_DIR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/style/check_format.cmake)
endif()
