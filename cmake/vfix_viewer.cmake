# The viewer page template compiled into the library (src/viewer/). The committed
# viewer/dist/template.html is used as is, unless node and npm are found and viewer/'s npm
# packages are installed (npm ci in viewer/, done by scripts/install-deps.sh): then the bundle
# is rebuilt from viewer/src whenever a source changes and the fresh build is compiled in.
# The test "viewer: committed bundle" checks that both are the same.
option(VFIX_VIEWER_REBUILD "Rebuild the viewer bundle when node, npm and viewer/node_modules are present" ON)
find_program(VFIX_NODE node)
find_program(VFIX_NPM npm)
set(VFIX_VIEWER_DIR ${PROJECT_SOURCE_DIR}/viewer)
set(VFIX_VIEWER_TEMPLATE ${VFIX_VIEWER_DIR}/dist/template.html)
set(VFIX_VIEWER_CAN_BUILD OFF)
if(VFIX_NODE AND VFIX_NPM AND EXISTS ${VFIX_VIEWER_DIR}/node_modules/esbuild)
  set(VFIX_VIEWER_CAN_BUILD ON)
endif()

if(VFIX_VIEWER_REBUILD AND VFIX_VIEWER_CAN_BUILD)
  file(GLOB vfix_viewer_sources CONFIGURE_DEPENDS ${VFIX_VIEWER_DIR}/src/*)
  set(VFIX_VIEWER_TEMPLATE ${PROJECT_BINARY_DIR}/viewer/template.html)
  add_custom_command(OUTPUT ${VFIX_VIEWER_TEMPLATE}
    COMMAND ${VFIX_NODE} ${VFIX_VIEWER_DIR}/build.mjs --out ${VFIX_VIEWER_TEMPLATE}
    DEPENDS ${vfix_viewer_sources} ${VFIX_VIEWER_DIR}/build.mjs ${VFIX_VIEWER_DIR}/package-lock.json
    COMMENT "Bundling the viewer page (esbuild)" VERBATIM)
  message(STATUS "vfix viewer: the page is rebuilt from viewer/src (node ${VFIX_NODE})")
else()
  message(STATUS "vfix viewer: using the committed viewer/dist/template.html")
endif()

set(vfix_viewer_cpp ${PROJECT_BINARY_DIR}/generated/viewer_template.cpp)
add_custom_command(OUTPUT ${vfix_viewer_cpp}
  COMMAND ${CMAKE_COMMAND} -DTEMPLATE=${VFIX_VIEWER_TEMPLATE} -DOUT=${vfix_viewer_cpp}
          -P ${PROJECT_SOURCE_DIR}/cmake/vfix_viewer_embed.cmake
  DEPENDS ${VFIX_VIEWER_TEMPLATE} ${PROJECT_SOURCE_DIR}/cmake/vfix_viewer_embed.cmake
  COMMENT "Embedding the viewer page" VERBATIM)
target_sources(vfix PRIVATE ${vfix_viewer_cpp})
# The page is one literal of about 600 kB: beyond the 65 536 characters the standard makes
# every compiler accept, which Clang's -Woverlength-strings names. GCC and Clang take it.
set_source_files_properties(${vfix_viewer_cpp} PROPERTIES
  COMPILE_OPTIONS "$<$<CXX_COMPILER_ID:Clang>:-Wno-overlength-strings>")
target_include_directories(vfix PRIVATE ${PROJECT_SOURCE_DIR}/src/viewer)
