# The work-precision benchmark of the simulation core (not a test: nothing here is timed
# by ctest). `tra_bench --report reports/performance` regenerates
# reports/performance/README.md; see that file.
add_executable(tra_bench
  bench_main.cpp
  heap_hook.cpp
  measure.cpp
  methods.cpp
  sweep.cpp
  callgrind.cpp
  profile.cpp
  report.cpp
  requirements_cost.cpp
  sensitivity.cpp
  tolerance.cpp
)
target_include_directories(tra_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(tra_bench PRIVATE tra_core tra_montecarlo tra_plot tra_test_support)
string(TOUPPER "${CMAKE_BUILD_TYPE}" tra_bench_config)
target_compile_definitions(tra_bench PRIVATE
  TRA_BENCH_BUILD_TYPE="${CMAKE_BUILD_TYPE}"
  TRA_BENCH_CXX_FLAGS="${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${tra_bench_config}}"
  TRA_BENCH_COMPILER="${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
  TRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The `tra` program, if it is built, for the Monte Carlo command's throughput
# (run as a separate process; no build dependency on it).
if(TARGET tra)
  target_compile_definitions(tra_bench PRIVATE TRA_BENCH_TRA_EXECUTABLE="$<TARGET_FILE:tra>")
endif()

# Smoke test: the program still runs end to end (a short t_end, a few
# settings, one repeat, a throw-away report). It asserts nothing about times.
add_test(NAME bench_smoke
  COMMAND tra_bench --quick --report ${CMAKE_CURRENT_BINARY_DIR}/quick-report)
set_tests_properties(bench_smoke PROPERTIES LABELS slow TIMEOUT ${TRA_TIMEOUT_slow})
add_test(NAME bench_requirements_cost_smoke COMMAND tra_bench --requirements --quick --quiet)
set_tests_properties(bench_requirements_cost_smoke PROPERTIES LABELS slow TIMEOUT ${TRA_TIMEOUT_slow})

# The cost of requirements (src/requirements) next to a Monte Carlo run's
# simulation: `tra_bench_requirements` prints it (not a test; the smoke test
# only runs it).
add_executable(tra_bench_requirements requirements_bench.cpp measure.cpp heap_hook.cpp)
target_include_directories(tra_bench_requirements PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/.. ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(tra_bench_requirements PRIVATE tra_core tra_montecarlo tra_requirements)
target_compile_definitions(tra_bench_requirements PRIVATE TRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME bench_requirements_smoke COMMAND tra_bench_requirements --quick)
set_tests_properties(bench_requirements_smoke PROPERTIES LABELS slow TIMEOUT ${TRA_TIMEOUT_slow})
