# drycoat tests. C++ unit tests (GoogleTest) and the Python/integration tests, all in ctest.
add_executable(coupling_unit_tests
  cpp/test_drag_law.cpp cpp/test_drag_integrator.cpp cpp/test_locator.cpp cpp/test_sampler.cpp
  cpp/test_rotating_frame.cpp)
target_link_libraries(coupling_unit_tests PRIVATE drycoat_coupling GTest::gtest_main)
include(GoogleTest)
gtest_discover_tests(coupling_unit_tests DISCOVERY_TIMEOUT 60)

# Python tests (Debian's interpreter has gmsh, meshio, numpy, matplotlib)
set(DRYCOAT_PY /usr/bin/python3)
foreach(t geometry postprocess allrun liggghts_drag sector air_smoke frame_fix)
  add_test(NAME python_${t}
           COMMAND ${DRYCOAT_PY} -m unittest -v test_${t}
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python_${t} PROPERTIES ENVIRONMENT "DRYCOAT_BUILD=${CMAKE_BINARY_DIR}" TIMEOUT 1500)
endforeach()
set_tests_properties(python_air_smoke PROPERTIES RUN_SERIAL TRUE)
# fix frame/rotating through LIGGGHTS (a lab-frame moving-mesh run among them, ~1 min)
set_tests_properties(python_frame_fix PROPERTIES LABELS integration)

# benchmarks: built, not run by ctest (see tests/bench/README.md)
add_executable(bench_coupling bench/bench_coupling.cpp)
target_link_libraries(bench_coupling PRIVATE drycoat_coupling VTK::FiltersCore VTK::CommonDataModel)
add_executable(sample_case_check cpp/sample_case_check.cpp)
target_link_libraries(sample_case_check PRIVATE drycoat_coupling)
