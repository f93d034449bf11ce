# ctest "python: install": installs the build tree into a temporary prefix and imports vfix
# from there (not from the build tree), loading a URDF the install put under share/vfix.
# -DBUILD_DIR -DWORK_DIR -DPYTHON -DPACKAGE_DIR (VFIX_PYTHON_INSTALL_DIR) -DDATA_DIR (share/vfix)
file(REMOVE_RECURSE ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix}
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed (${rc})")
endif()
if(IS_ABSOLUTE ${PACKAGE_DIR})
  set(site ${PACKAGE_DIR})
else()
  set(site ${prefix}/${PACKAGE_DIR})
endif()
set(check "import vfix, numpy as np; assert vfix.__file__.startswith('${site}'), vfix.__file__; \
r = vfix.load_urdf('${prefix}/${DATA_DIR}/urdf/retinal_robot.urdf', tip='tool_tip'); \
c = vfix.CycleSolver(r, [vfix.Dot(point=r.fk(np.zeros(6))[0], epsilon=1e-4)]); \
assert c.step(np.zeros(6)).status in ('ok', 'dead_band'); print('imported', vfix.__version__, 'from', vfix.__file__)")
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=PYTHONPATH PYTHONPATH=${site} ${PYTHON} -c "${check}"
                WORKING_DIRECTORY ${WORK_DIR} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "import vfix from ${site} failed (${rc})")
endif()
