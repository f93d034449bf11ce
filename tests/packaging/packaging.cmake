# Packaging tests (include()d from tests/CMakeLists.txt):
# 1. install the build tree to a temporary prefix, configure and build a consumer project that
#    uses find_package(vfix) + vfix::vfix + <vfix/vfix.hpp>, and run it on an installed URDF;
#    then build and run the README's tutorial against the same installed package;
# 2. the README's tutorial and examples/00_quickstart.cpp are the same program;
# 3. the umbrella header lists every public header.
# Needs the whole build tree built first (the install step installs the library and the tool).
set(_vfix_pkg_dir ${CMAKE_CURRENT_LIST_DIR})
set(_vfix_pkg_work ${PROJECT_BINARY_DIR}/packaging_test)

add_test(NAME "packaging: install, find_package(vfix) from a consumer, build and run it"
  COMMAND ${CMAKE_COMMAND}
    -DVFIX_BUILD_DIR=${PROJECT_BINARY_DIR}
    -DVFIX_CONFIG=$<CONFIG>
    -DWORK_DIR=${_vfix_pkg_work}
    -DCONSUMER_SOURCE=${_vfix_pkg_dir}/consumer
    -DREADME=${PROJECT_SOURCE_DIR}/README.md
    -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
    "-DCONSUMER_CXX_FLAGS=${CMAKE_CXX_FLAGS}"
    -P ${_vfix_pkg_dir}/scripts/install_and_consume.cmake)
set_tests_properties("packaging: install, find_package(vfix) from a consumer, build and run it"
  PROPERTIES TIMEOUT 600 LABELS packaging)

add_test(NAME "packaging: the README's tutorial is examples/00_quickstart.cpp"
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md
    -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/00_quickstart.cpp
    -P ${_vfix_pkg_dir}/scripts/check_readme_tutorial.cmake)
set_tests_properties("packaging: the README's tutorial is examples/00_quickstart.cpp" PROPERTIES LABELS packaging)

add_test(NAME "packaging: vfix/vfix.hpp includes every public header"
  COMMAND ${CMAKE_COMMAND} -DINCLUDE_DIR=${PROJECT_SOURCE_DIR}/include
    -P ${_vfix_pkg_dir}/scripts/check_umbrella.cmake)
set_tests_properties("packaging: vfix/vfix.hpp includes every public header" PROPERTIES LABELS packaging)
