include(GoogleTest)

# Shared plants with known solutions and the independent reference solver.
file(GLOB TRA_TEST_SUPPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
list(FILTER TRA_TEST_SUPPORT_SOURCES EXCLUDE REGEX "_test\\.cpp$")
if(TRA_TEST_SUPPORT_SOURCES)
  add_library(tra_test_support STATIC ${TRA_TEST_SUPPORT_SOURCES})
else()
  add_library(tra_test_support INTERFACE)
endif()
target_include_directories(tra_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
if(TRA_TEST_SUPPORT_SOURCES)
  target_include_directories(tra_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(tra_test_support PUBLIC tra_core Eigen3::Eigen)
endif()

# Two tiers of tests, as ctest labels: `unit`, the fast ones (`ctest -L unit`), and `slow` (`ctest -L slow`):
# the install, the headless browser, mpirun, whole studies and reports, anything over about a second of a
# Release build's `ctest -j2` or over about half a second of CPU time with the sanitizers (TRA_SANITIZE).
# Every test carries exactly one of the two; the test tiers_label_every_test checks it.
set(TRA_TIMEOUT_unit 120)
set(TRA_TIMEOUT_slow 900)

# The slow tests of the test files: a file (under tests/) alone puts all of its tests in the slow tier; a
# file followed by test names puts those tests there and leaves the file's other tests in the unit tier.
set(TRA_SLOW_TESTS
  montecarlo/lanes_test.cpp
    MontecarloLanes.RobustnessStudy
  cli/optimize_command_test.cpp
    OptimizeCommand.FiguresAreDrawnWhenGnuplotIsThere
    OptimizeCommand.Dopri5ByDefaultCrossCheckedAgainstCvode
    OptimizeCommand.MarginConstraintsHoldOnTheBestGainsAsTraLinearizeFindsThem
    OptimizeCommand.WritesItsFilesAndBestIniReproducesJBitForBit
  cli/optimize_requirements_test.cpp
    OptimizeRequirements.ConstrainedDesignsMeetTheirRequirementAsTraSimulateFindsIt
    OptimizeRequirements.ARobustDesignsConstraintsAreThoseTraMontecarloFindsForItsGains
  cli/ranks_test.cpp                 # mpirun
  cli/simulate_command_test.cpp
    CliTest.ExecutableExitCodes
    CliTest.ASignalDuringARunLeavesNoTemporaryAndTheEarlierFiles
  fit/coverage_test.cpp
    Coverage.TheTrueValuesLieInsideThe95PercentIntervalsAtTheDefaults
  fit/run_test.cpp
    RunFit.Case2PidFromOneStartStopsShortOfTheTruthTheDefaultsFindIt
  fuzz/parsers_test.cpp
    Fuzz.NoiseReaderTakesOrRefusesEveryMutant
    Fuzz.FitDataReaderTakesOrRefusesEveryMutant
    Fuzz.OptionParserTakesOrRefusesEveryMutant
  linear/analysis_test.cpp
    LinearVsSimulator.SmallestDestabilisingDelayIsTheDelayMarginRoundedUp
  linear/margins_test.cpp
    Margins.PeakSensitivityOfThePdLoop
  linear/report_test.cpp
    AnalysisReport.TheCommittedReportIsTheOneTheCommandWrites
  montecarlo/comm_test.cpp           # mpirun
  montecarlo/engine_test.cpp
    MontecarloTest.ThreadCountDoesNotChangeTheResult
    MontecarloTest.ResumeAfterAnInterruptionEqualsAnUninterruptedStudy
    MontecarloTest.AFailedFinalWriteLeavesNoSummaryOfAMixedSet
    MontecarloTest.SigintSavesTheFinishedRunsAndResumeCompletesThem
    MontecarloTest.SigkillLosesOnlyTheRunsSinceTheLastCheckpoint
    MontecarloTest.SigkillAfterAFewSecondsKeepsMostRuns
    MontecarloTest.TwoStudiesIntoOneFolderAtOnceRunOne
    MontecarloTest.ProgressGoesToAPipeAsLines
    MontecarloTest.ReportIsSelfContained
    MontecarloTest.EnvelopePanelsShareOneYRange
    MontecarloTest.SobolIndicesFromTheSaltelliDesign
    MontecarloTest.LossOfControlIsClassifiedFirstAndSummarisedApart
    MontecarloTest.Dopri5AndCvodeGiveTheSameStudy
  montecarlo/browser_test.cpp        # headless Chromium
  montecarlo/requirements_study_test.cpp
    RequirementsStudy.KeptControlIsViolatedExactlyWhenLostControlIsOne
    RequirementsStudy.TheReportsRequirementsSectionShowsSummaryJson
    RequirementsStudy.SobolIndicesOfEveryRobustnessColumn
  montecarlo/shard_test.cpp
    ShardTest.FourShardsOfACase1StudyMergeIntoTheSingleRun
    ShardTest.ASobolStudySplitsByWholeBaseRows
  montecarlo/subset_test.cpp
    SubsetStudy.TheMeanOverSeedsOfOneInAMillionIsUnbiased
    SubsetStudy.AgreesWithCrudeMonteCarloNearOneInAThousand
  optimize/checkpoint_test.cpp
    CheckpointTest.ResumedRunEqualsTheUninterruptedOne
    CheckpointTest.AFailedFinalWriteKeepsTheCheckpointAndWritesNoResult
    CheckpointTest.SigkillLosesOnlyTheEvaluationsSinceThePeriodicCheckpoint
    CheckpointTest.SigkillDuringASweepLosesOnlyTheEvaluationsSinceThePeriodicCheckpoint
  paper/figures_test.cpp
    Figures.EveryFigureIsDrawnByGnuplot
  paper/reproduce_test.cpp
    ReproduceCommitted.RobustnessCsvEqualsFreshRuns
    ReproduceCommand.TwoRunsGiveByteIdenticalMarkdownAndCsv
  sim/accuracy_test.cpp              # every case against the reference solver
  support/reference_solver_test.cpp
    ReferenceSolverEvents.Case2EventTimesIndependentOfStep
  worstcase/falsification_test.cpp
    Falsification.TheSearchFindsAViolationThatRandomSamplingWithItsBudgetMisses
  worstcase/worstcase_test.cpp
    WorstcaseTest.TheMonteCarloReportShowsTheWorstCase
    WorstcaseTest.TheRobustnessStudyAtTheDefaults
    WorstcaseTest.ProgressGoesToAFileAsLines
    WorstcaseTest.CompareRefusesAFolderBeingWritten
)
set(TRA_SLOW_FILES)
set(TRA_SLOW_NAMES)  # the single tests, for tiers_label_every_test: a renamed one must not fall into `unit`
foreach(entry ${TRA_SLOW_TESTS})
  if(entry MATCHES "_test\\.cpp$")
    if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${entry})
      message(FATAL_ERROR "tests/CMakeLists.txt: TRA_SLOW_TESTS names tests/${entry}, which does not exist")
    endif()
    set(slow_file ${entry})
    list(APPEND TRA_SLOW_FILES ${slow_file})
    set(TRA_SLOW_IN_${slow_file})
  elseif(NOT DEFINED slow_file)
    message(FATAL_ERROR "tests/CMakeLists.txt: TRA_SLOW_TESTS names ${entry} before any test file")
  else()
    list(APPEND TRA_SLOW_IN_${slow_file} ${entry})
    string(APPEND TRA_SLOW_NAMES "${entry}\n")
  endif()
endforeach()
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/slow_tests.txt "${TRA_SLOW_NAMES}")

# One executable per test file: tests/<dir>/<name>_test.cpp -> test_<dir>_<name>.
file(GLOB_RECURSE TRA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
foreach(source ${TRA_TEST_SOURCES})
  file(RELATIVE_PATH rel ${CMAKE_CURRENT_SOURCE_DIR} ${source})
  string(REGEX REPLACE "_test\\.cpp$" "" name ${rel})
  string(REPLACE "/" "_" name ${name})
  set(target test_${name})
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE tra_cli tra_requirements tra_test_support GTest::gtest GTest::gtest_main)
  target_compile_definitions(${target} PRIVATE
    TRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    TRA_EXECUTABLE="$<TARGET_FILE:tra>")
  add_dependencies(${target} tra)
  if(TRA_SANITIZE)
    # The test files hold assertions and set-up, not the numerics (the code under test and the reference
    # solver are libraries built at -O1): at -O0 they compile three times faster under the sanitizers.
    target_compile_options(${target} PRIVATE -O0)
  endif()
  if(NOT rel IN_LIST TRA_SLOW_FILES)
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit TIMEOUT ${TRA_TIMEOUT_unit})
  elseif("${TRA_SLOW_IN_${rel}}" STREQUAL "")
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS slow TIMEOUT ${TRA_TIMEOUT_slow})
  else()
    list(JOIN TRA_SLOW_IN_${rel} ":" filter)
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_FILTER ${filter} TEST_LIST ${target}_SLOW
                         PROPERTIES LABELS slow TIMEOUT ${TRA_TIMEOUT_slow})
    gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 TEST_FILTER -${filter} TEST_LIST ${target}_UNIT
                         PROPERTIES LABELS unit TIMEOUT ${TRA_TIMEOUT_unit})
  endif()
endforeach()

# The install: the package found and used by a project outside the tree,
# the installed tra finding its studies without the source tree, the Python
# module (when built) imported from the prefix.
add_test(NAME install_and_consume
         COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}
                 -DPREFIX=${CMAKE_BINARY_DIR}/install-test -DCONFIG=${CMAKE_BUILD_TYPE} -DSANITIZE=${TRA_SANITIZE}
                 -DPYTHON=$<IF:$<BOOL:${TRA_PYTHON_MODULE}>,${Python3_EXECUTABLE},> -DPYTHON_DIR=${TRA_PYTHON_INSTALL_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.cmake)
set_tests_properties(install_and_consume PROPERTIES LABELS slow TIMEOUT ${TRA_TIMEOUT_slow})

# Every command line of the README and of docs/ run as written, on small budgets (tests/docs/examples_test.py);
# in the Release build only (it checks the pages, not the code: the sanitizer build runs the code's own tests).
if(NOT TRA_SANITIZE)
  find_package(Python3 COMPONENTS Interpreter)
  set(TRA_EXAMPLES_PYTHON "")  # the ```python blocks run with the module, when it is built
  if(TRA_PYTHON_MODULE)
    set(TRA_EXAMPLES_PYTHON --python ${PROJECT_BINARY_DIR}/python)
  endif()
  if(Python3_Interpreter_FOUND)
    add_test(NAME docs_examples_run
             COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/docs/examples_test.py ${PROJECT_SOURCE_DIR}
                     $<TARGET_FILE:tra> ${TRA_EXAMPLES_PYTHON})
    # The examples test itself, on constructed pages: one without a runnable example fails.
    add_test(NAME docs_examples_self_test
             COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/docs/examples_self_test.py)
    set_tests_properties(docs_examples_self_test PROPERTIES LABELS unit TIMEOUT ${TRA_TIMEOUT_unit})
  else()
    add_test(NAME docs_examples_run COMMAND ${CMAKE_COMMAND} -E echo
             "docs_examples_run needs python3 (packages-test.txt): apt-get install python3")
    set_tests_properties(docs_examples_run PROPERTIES WILL_FAIL ON)
  endif()
  set_tests_properties(docs_examples_run PROPERTIES LABELS slow TIMEOUT ${TRA_TIMEOUT_slow})
endif()

# The Python module `tra` (src/python) against the program, and the example script of docs/python.md,
# run by the python the module is built for, importing it from the build tree.
if(TRA_PYTHON_MODULE)
  set(TRA_PYTHON_ENV PYTHONPATH=${PROJECT_BINARY_DIR}/python TRA=$<TARGET_FILE:tra> TRA_SOURCE=${PROJECT_SOURCE_DIR}
                     TRA_STUDIES_DIR=${PROJECT_SOURCE_DIR}/studies PYTHONDONTWRITEBYTECODE=1)
  add_test(NAME python_module
           COMMAND ${CMAKE_COMMAND} -E env ${TRA_PYTHON_ENV}
                   ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python/module_test.py)
  set_tests_properties(python_module PROPERTIES LABELS slow TIMEOUT ${TRA_TIMEOUT_slow})
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import matplotlib" RESULT_VARIABLE TRA_NO_MATPLOTLIB
                  OUTPUT_QUIET ERROR_QUIET)
  if(TRA_NO_MATPLOTLIB EQUAL 0)
    add_test(NAME python_paper_figure
             COMMAND ${CMAKE_COMMAND} -E env ${TRA_PYTHON_ENV}
                     ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/docs/python/paper_figure.py
                     ${CMAKE_CURRENT_BINARY_DIR}/python_paper_figure.png)
    set_tests_properties(python_paper_figure PROPERTIES LABELS slow TIMEOUT ${TRA_TIMEOUT_slow}
                         PASS_REGULAR_EXPRESSION "wrote .*python_paper_figure.png")
  else()
    message(STATUS "python_paper_figure: not run (matplotlib not found for ${Python3_EXECUTABLE})")
  endif()
endif()

# Every test of the build tree in exactly one tier, and every single test TRA_SLOW_TESTS names among the slow ones.
add_test(NAME tiers_label_every_test
         COMMAND ${CMAKE_COMMAND} -DCTEST=${CMAKE_CTEST_COMMAND} -DBUILD=${CMAKE_BINARY_DIR}
                 -DSLOW_NAMES=${CMAKE_CURRENT_BINARY_DIR}/slow_tests.txt -P ${CMAKE_CURRENT_SOURCE_DIR}/check_tiers.cmake)
set_tests_properties(tiers_label_every_test PROPERTIES LABELS unit TIMEOUT ${TRA_TIMEOUT_unit})

# The work-precision benchmark (a program, not timed tests; one smoke test).
add_subdirectory(bench)
