# drycoat tests, all in ctest, with labels (README.md "Tests" gives each tier's time):
#   unit         no Gmsh, OpenFOAM or LIGGGHTS run: C++ GoogleTest, Python parsing/analysis, the CLI
#                without numpy; < 20 s in all
#   integration  a tool runs for real (LIGGGHTS with our fixes, the OpenFOAM smoke case, Gmsh, sector DEM,
#                the fault suite)
#   regression   golden outputs of whole scenes (tests/regression/<case>/, regress.py)
#   fresh        the README's first command on a bare Debian 12 root (debootstrap; tests/fresh/)
# ./Allrun --test runs all but fresh; .ci/run runs fresh after it.
add_executable(coupling_unit_tests
  cpp/test_drag_law.cpp cpp/test_drag_integrator.cpp cpp/test_locator.cpp cpp/test_sampler.cpp
  cpp/test_rotating_frame.cpp)
target_link_libraries(coupling_unit_tests PRIVATE drycoat_coupling GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(coupling_unit_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Python tests: one ctest entry per unittest.TestCase class (a failure names the case), found by
# tests/list_tests.py from the test files (each states its tier: TIER = "unit" | "integration").
set(DRYCOAT_PY /usr/bin/python3)
file(GLOB _py_tests ${CMAKE_CURRENT_SOURCE_DIR}/python/test_*.py)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_py_tests} ${CMAKE_CURRENT_SOURCE_DIR}/list_tests.py)
execute_process(COMMAND ${DRYCOAT_PY} ${CMAKE_CURRENT_SOURCE_DIR}/list_tests.py
                OUTPUT_VARIABLE _py_cases RESULT_VARIABLE _py_rc)
if(NOT _py_rc EQUAL 0)
  message(FATAL_ERROR "tests/list_tests.py failed: ${_py_rc}")
endif()
string(REPLACE "\n" ";" _py_cases "${_py_cases}")
foreach(_line ${_py_cases})
  if(_line STREQUAL "")
    continue()
  endif()
  string(REPLACE " " ";" _f "${_line}")
  list(GET _f 0 _tier)
  list(GET _f 1 _serial)
  list(GET _f 2 _case)
  add_test(NAME py.${_case} COMMAND ${DRYCOAT_PY} -m unittest -v ${_case}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  if(_tier STREQUAL "unit")
    set(_timeout 60)
  else()
    set(_timeout 1500)
  endif()
  set_tests_properties(py.${_case} PROPERTIES LABELS ${_tier} TIMEOUT ${_timeout}
                       ENVIRONMENT "DRYCOAT_BUILD=${CMAKE_BINARY_DIR}")
  if(_serial)
    set_tests_properties(py.${_case} PROPERTIES RUN_SERIAL TRUE)
  endif()
endforeach()

# fault injection: bad input table, kill -9 and resume, corrupted outputs, the lock
add_test(NAME reliability_faults COMMAND ${DRYCOAT_PY} ${CMAKE_CURRENT_SOURCE_DIR}/reliability/faults.py)
set_tests_properties(reliability_faults PROPERTIES LABELS integration TIMEOUT 2400 RUN_SERIAL TRUE
                     ENVIRONMENT "DRYCOAT_BUILD=${CMAKE_BINARY_DIR}")

# the bare machine: debootstrap, python3 + git, git clone, the CLI with the standard library,
# then ./Allrun --setup air (about 13 min: setup is 8)
add_test(NAME fresh_machine COMMAND ${DRYCOAT_PY} ${CMAKE_CURRENT_SOURCE_DIR}/fresh/fresh_machine.py)
set_tests_properties(fresh_machine PROPERTIES LABELS fresh TIMEOUT 3600 RUN_SERIAL TRUE)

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
