# Fails when viewer/dist/template.html (committed) differs from a fresh esbuild build of viewer/src.
#   cmake -DNODE=node -DVIEWER=viewer -DOUT=fresh.html -P check_bundle.cmake
execute_process(COMMAND ${NODE} ${VIEWER}/build.mjs --out ${OUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the viewer bundle did not build")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT} ${VIEWER}/dist/template.html RESULT_VARIABLE diff)
if(NOT diff EQUAL 0)
  message(FATAL_ERROR "viewer/dist/template.html differs from a fresh build: run `node viewer/build.mjs` and commit it")
endif()
