# drycoat tests, all in ctest, with labels:
#   unit         fast checks of one piece (C++ GoogleTest, Python parsing/analysis, Allrun's checks)
#   integration  a tool chain runs for real (LIGGGHTS with our fix, OpenFOAM smoke case, sector DEM)
#   regression   golden outputs of whole scenes (tests/regression/<case>/, regress.py)
# ctest -L unit runs the fast suite alone.
add_executable(coupling_unit_tests
  cpp/test_drag_law.cpp cpp/test_drag_integrator.cpp cpp/test_locator.cpp cpp/test_sampler.cpp
  cpp/test_rotating_frame.cpp)
target_link_libraries(coupling_unit_tests PRIVATE drycoat_coupling GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(coupling_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Python tests (Debian's interpreter has gmsh, meshio, numpy, matplotlib)
set(DRYCOAT_PY /usr/bin/python3)
set(DRYCOAT_PY_UNIT geometry postprocess allrun regression_runner orphans)
set(DRYCOAT_PY_INTEGRATION liggghts_drag sector air_smoke paraview frame_fix contacts events_fixes chamber_dem
    fix_restart drift_probe mixture pipe)
foreach(t ${DRYCOAT_PY_UNIT} ${DRYCOAT_PY_INTEGRATION})
  add_test(NAME python_${t}
           COMMAND ${DRYCOAT_PY} -m unittest -v test_${t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_${t} PROPERTIES ENVIRONMENT "DRYCOAT_BUILD=${CMAKE_BINARY_DIR}" TIMEOUT 1500)
endforeach()
foreach(t ${DRYCOAT_PY_UNIT})
  set_tests_properties(python_${t} PROPERTIES LABELS unit)
endforeach()
foreach(t ${DRYCOAT_PY_INTEGRATION})
  set_tests_properties(python_${t} PROPERTIES LABELS integration)
endforeach()
set_tests_properties(python_air_smoke python_mixture PROPERTIES RUN_SERIAL TRUE)
# fix frame/rotating through LIGGGHTS (a lab-frame moving-mesh run among them, ~1 min)
set_tests_properties(python_frame_fix PROPERTIES LABELS integration)
# fixes contact/events and exit/zone through LIGGGHTS (some runs on 2 MPI ranks, ~1.5 min)
set_tests_properties(python_events_fixes PROPERTIES LABELS integration)
# our fixes continued from LIGGGHTS restart files against uninterrupted runs (~10 s)

# fault injection: bad input table, kill -9 and resume, corrupted outputs, the lock
add_test(NAME reliability_faults COMMAND ${DRYCOAT_PY} ${CMAKE_CURRENT_SOURCE_DIR}/reliability/faults.py)
set_tests_properties(reliability_faults PROPERTIES LABELS integration TIMEOUT 2400 RUN_SERIAL TRUE
                     ENVIRONMENT "DRYCOAT_BUILD=${CMAKE_BINARY_DIR}")

# golden regressions: one ctest entry per case folder; a case that reuses another's air
# field runs after it (the runs folder is shared)
set(DRYCOAT_REGRESSION_RUNS ${CMAKE_BINARY_DIR}/regression-runs)
file(GLOB _cases RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}/regression ${CMAKE_CURRENT_SOURCE_DIR}/regression/*/case.json)
foreach(c ${_cases})
  get_filename_component(_dir ${c} DIRECTORY)
  add_test(NAME regression_${_dir}
           COMMAND ${DRYCOAT_PY} ${CMAKE_CURRENT_SOURCE_DIR}/regression/regress.py run ${_dir}
                   --runs ${DRYCOAT_REGRESSION_RUNS})
  set_tests_properties(regression_${_dir} PROPERTIES LABELS regression TIMEOUT 2400
                       ENVIRONMENT "DRYCOAT_BUILD=${CMAKE_BINARY_DIR}")
endforeach()
set_tests_properties(regression_air-coarse PROPERTIES FIXTURES_SETUP air_coarse_field RUN_SERIAL TRUE)
set_tests_properties(regression_chamber-air-coarse regression_pipe-dem-short PROPERTIES FIXTURES_REQUIRED air_coarse_field)

# benchmarks: built, not run by ctest (see tests/bench/README.md)
add_executable(bench_coupling bench/bench_coupling.cpp)
target_link_libraries(bench_coupling PRIVATE drycoat_coupling VTK::FiltersCore VTK::CommonDataModel)
add_executable(sample_case_check cpp/sample_case_check.cpp)
target_link_libraries(sample_case_check PRIVATE drycoat_coupling)
add_executable(wall_values_check cpp/wall_values_check.cpp)
target_link_libraries(wall_values_check PRIVATE drycoat_coupling)
