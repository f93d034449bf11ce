# libFuzzer targets: URDF loading, scenario parsing, QP JSON. Built only with
# -DVFIX_BUILD_FUZZ=ON (hooked from tests/CMakeLists.txt) in a separate clang build directory:
#     CC=clang-14 CXX=clang++-14 cmake -S . -B build/fuzz -DVFIX_BUILD_FUZZ=ON \
#       -DCMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer"
# (the library is then instrumented for coverage too). scripts/ci-fuzz.sh does all of it and
# runs each target on its seed corpus fuzz/corpus/<target>/ for a fixed time.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "VFIX_BUILD_FUZZ needs clang (libFuzzer); configure with CXX=clang++-14")
endif()

set(VFIX_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
foreach(target urdf scenario qp_json)
  add_executable(vfix_fuzz_${target} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_${target}.cpp)
  target_link_libraries(vfix_fuzz_${target} PRIVATE vfix vfix_warnings)
  target_compile_options(vfix_fuzz_${target} PRIVATE ${VFIX_FUZZ_FLAGS})
  target_link_options(vfix_fuzz_${target} PRIVATE ${VFIX_FUZZ_FLAGS})
  target_compile_definitions(vfix_fuzz_${target} PRIVATE VFIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
