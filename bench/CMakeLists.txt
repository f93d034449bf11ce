# Benchmarks (not tests): each bench/*.cpp is one executable, vfix_bench_<name>.
find_package(benchmark REQUIRED)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src ${bench_sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(vfix_bench_${name} ${src})
  target_link_libraries(vfix_bench_${name} PRIVATE vfix vfix_warnings benchmark::benchmark
    NLopt::nlopt)
  target_compile_definitions(vfix_bench_${name} PRIVATE VFIX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
