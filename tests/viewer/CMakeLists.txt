# The viewer: C++ unit tests of the page writer, and the pages in headless Chromium.
file(GLOB viewer_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(viewer_test_sources)
  add_executable(vfix_tests_viewer ${viewer_test_sources})
  target_link_libraries(vfix_tests_viewer PRIVATE vfix_test_support vfix_warnings nlohmann_json::nlohmann_json)
  catch_discover_tests(vfix_tests_viewer TEST_PREFIX "viewer: " WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  EXTRA_ARGS --warn NoTests)
endif()

set(viewer_dir ${PROJECT_SOURCE_DIR}/viewer)
find_program(VFIX_CHROMIUM NAMES chromium chromium-browser)
if(VFIX_NODE AND EXISTS ${viewer_dir}/node_modules/esbuild)
  add_test(NAME "viewer: committed bundle equals a fresh build"
    COMMAND ${CMAKE_COMMAND} -DNODE=${VFIX_NODE} -DVIEWER=${viewer_dir} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/fresh.html
            -P ${CMAKE_CURRENT_SOURCE_DIR}/check_bundle.cmake)
else()
  message(STATUS "vfix viewer: node or viewer/node_modules missing, the bundle test is not registered")
endif()

if(TARGET vfix_tool AND VFIX_NODE AND VFIX_CHROMIUM AND EXISTS ${viewer_dir}/node_modules/puppeteer-core)
  set(pages ${CMAKE_CURRENT_BINARY_DIR}/pages)
  add_test(NAME "viewer: pages written"
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_pages.sh $<TARGET_FILE:vfix_tool> ${PROJECT_SOURCE_DIR} ${pages})
  set_tests_properties("viewer: pages written" PROPERTIES FIXTURES_SETUP vfix_viewer_pages)
  add_test(NAME "viewer: pages in headless chromium"
    COMMAND ${VFIX_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.mjs --chromium ${VFIX_CHROMIUM} --dir ${pages}
            --screenshots ${pages}/screenshots --max-load-ms 3000
            demo dot direction line spin plane sphere rcm_cone port_rcm hostile events)
  set_tests_properties("viewer: pages in headless chromium" PROPERTIES FIXTURES_REQUIRED vfix_viewer_pages
    TIMEOUT 240 RUN_SERIAL ON)
else()
  message(STATUS "vfix viewer: node, chromium or puppeteer-core missing, the browser tests are not registered")
endif()
