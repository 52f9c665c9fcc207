find_package(GTest REQUIRED)
file(GLOB TEST_SOURCES CONFIGURE_DEPENDS cpp/*.cpp)
add_executable(msnav_tests ${TEST_SOURCES})
target_link_libraries(msnav_tests PRIVATE msnav_experiment GTest::gtest GTest::gtest_main)
target_compile_definitions(msnav_tests PRIVATE MSNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                                               MSNAV_BIN="$<TARGET_FILE:msnav>")
add_dependencies(msnav_tests msnav)
include(GoogleTest)
# A test that hangs (an input read for ever, a lock never released) fails at the
# time-out rather than holding CI: far above any test's run, not a measure of speed.
gtest_discover_tests(msnav_tests WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS unit TIMEOUT 1500)

# The model-equation tests alone, for a build that runs only them in seconds
# (the image's MSNAV_TESTS=quick): not built by default, run directly, not by ctest.
add_executable(msnav_model_equation_tests EXCLUDE_FROM_ALL cpp/test_model_equations.cpp)
target_link_libraries(msnav_model_equation_tests PRIVATE msnav_experiment GTest::gtest GTest::gtest_main)

# The analysis script's tests (Debian's python3), including a run on real smoke results.
add_test(NAME python_analysis
         COMMAND /usr/bin/python3 -m unittest discover -s tests/python -v
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(python_analysis PROPERTIES LABELS python
                     ENVIRONMENT "MSNAV_BIN=$<TARGET_FILE:msnav>")

# A real one-node Slurm cluster running the smoke experiment as a job array.
add_test(NAME slurm_job_array COMMAND ${CMAKE_SOURCE_DIR}/tests/slurm/run_test.sh
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
set_tests_properties(slurm_job_array PROPERTIES LABELS slurm TIMEOUT 600 RUN_SERIAL TRUE
                     ENVIRONMENT "MSNAV_BIN=$<TARGET_FILE:msnav>")

# scripts/bench (quick mode) prints one JSON document with every figure positive;
# it needs the benchmark suite of this build tree.
if(MSNAV_BUILD_BENCHMARKS)
  add_test(NAME bench_json COMMAND /usr/bin/python3 ${CMAKE_SOURCE_DIR}/tests/bench/check_bench_json.py
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(bench_json PROPERTIES LABELS bench TIMEOUT 900 RUN_SERIAL TRUE
                       ENVIRONMENT "MSNAV_BUILD_DIR=${CMAKE_BINARY_DIR}")
endif()
