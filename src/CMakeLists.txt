# Helpers every part uses (files, numbers, text, progress, the seeded normal
# stream), depending on nothing else of tra.
add_library(tra_base
  base/files.cpp
  base/folder_lock.cpp
  base/format.cpp
  base/input_file.cpp
  base/normal_stream.cpp
  base/number.cpp
  base/progress.cpp
  base/stop_signal.cpp
  base/text.cpp
)
target_include_directories(tra_base PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/tra>)
target_link_libraries(tra_base PUBLIC Threads::Threads)  # base/parallel.hpp

# Requirements in signal temporal logic: the formula reader and printer,
# robustness over a run's signals, subset simulation for rare events.
add_library(tra_requirements
  requirements/parse.cpp
  requirements/robustness.cpp
  requirements/subset_simulation.cpp
)
target_link_libraries(tra_requirements PUBLIC tra_base)

add_library(tra_core
  config/ini.cpp
  config/option.cpp
  config/settings.cpp
  model/options.cpp
  model/params.cpp
  model/events.cpp
  model/noise.cpp
  model/plant.cpp
  metrics/metrics.cpp
  sim/cvode/cvode.cpp
  sim/cvode/serial_ops.cpp
  sim/dopri5.cpp
  sim/result.cpp
  sim/gradient_check.cpp
  sim/sensitivity.cpp
  sim/simulator.cpp
  sim/lanes/kernel.cpp
  io/study.cpp
  io/output.cpp
  io/csv.cpp
  io/noise_file.cpp
  io/run_files.cpp
  io/study_requirements.cpp
)
# The lanes' kernels (src/sim/lanes): one file per instruction set, compiled
# with its flags and chosen at run time, so the same binary runs on a CPU
# without AVX2. No floating-point contraction in them or in the simulator
# they must agree with bit for bit (the default flags give none on x86-64;
# this keeps it so under -march=native).
set_source_files_properties(sim/simulator.cpp sim/lanes/kernel.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND xsimd_FOUND)
  target_sources(tra_core PRIVATE sim/lanes/kernel_sse2.cpp sim/lanes/kernel_avx2.cpp sim/lanes/kernel_avx512.cpp)
  set_source_files_properties(sim/lanes/kernel_sse2.cpp PROPERTIES COMPILE_OPTIONS "-msse2;-ffp-contract=off")
  set_source_files_properties(sim/lanes/kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma;-ffp-contract=off")
  set_source_files_properties(sim/lanes/kernel_avx512.cpp
                              PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx2;-mfma;-ffp-contract=off")
  set_source_files_properties(sim/lanes/kernel.cpp PROPERTIES COMPILE_DEFINITIONS TRA_LANES_X86=1)
  get_target_property(TRA_XSIMD_INCLUDE xsimd INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT TRA_XSIMD_INCLUDE STREQUAL "/usr/include")  # a system directory must not come first
    set_source_files_properties(sim/lanes/kernel_sse2.cpp sim/lanes/kernel_avx2.cpp sim/lanes/kernel_avx512.cpp
                                PROPERTIES INCLUDE_DIRECTORIES "${TRA_XSIMD_INCLUDE}")
  endif()
endif()
target_include_directories(tra_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/tra>)
target_link_libraries(tra_core PUBLIC
  tra_base tra_requirements
  SUNDIALS::cvodes SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
  SUNDIALS::sunnonlinsolfixedpoint SUNDIALS::sunnonlinsolnewton
  nlohmann_json::nlohmann_json Threads::Threads)

# The processes of a study (`Comm`): one, or the ranks of an MPI job when
# MPI was found and mpirun started the process.
add_library(tra_parallel
  parallel/comm.cpp
)
target_include_directories(tra_parallel PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                               $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/tra>)
target_link_libraries(tra_parallel PRIVATE tra_base)  # base/bytes.hpp
if(MPI_CXX_FOUND)
  target_link_libraries(tra_parallel PRIVATE MPI::MPI_CXX)
  # PUBLIC so that the tests know to run the mpirun test, and with what.
  target_compile_definitions(tra_parallel PUBLIC TRA_HAVE_MPI=1 TRA_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# Figures: the gnuplot runner and the one routine that draws a figure into
# its files (the studies' reports all draw through it).
add_library(tra_plot
  plot/figure.cpp
  plot/gnuplot.cpp
  plot/trajectory_figure.cpp
)
target_include_directories(tra_plot PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                           $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/tra>)
target_link_libraries(tra_plot PUBLIC tra_core)  # plot/trajectory_figure.cpp: a run's rows and parameters

# Parameter fitting (`tra fit`): weighted least squares of simulations
# against data or metric targets with NLopt, the statistics at the optimum,
# the synthetic coverage check.
add_library(tra_fit
  fit/analysis.cpp
  fit/command.cpp
  fit/coverage.cpp
  fit/data.cpp
  fit/diagnostics.cpp
  fit/evaluate.cpp
  fit/figures.cpp
  fit/options.cpp
  fit/output.cpp
  fit/profile.cpp
  fit/problem.cpp
  fit/run.cpp
  fit/setup.cpp
  fit/solve.cpp
)
target_link_libraries(tra_fit PUBLIC tra_core tra_plot)
target_link_libraries(tra_fit PUBLIC Eigen3::Eigen)  # fit/analysis.hpp holds the Jacobian as an Eigen matrix
target_link_libraries(tra_fit PRIVATE NLopt::nlopt)  # fit/solve.cpp

# Linear analysis (`tra linearize`): the loop's state-space model about an
# operating point, exact ZOH discretisation, poles and margins, figures.
add_library(tra_linear
  linear/analysis.cpp
  linear/margins.cpp
  linear/options.cpp
  linear/output.cpp
  linear/report.cpp
  linear/state_space.cpp
)
target_link_libraries(tra_linear PUBLIC tra_core tra_plot Eigen3::Eigen)

# The paper report of `tra reproduce`: runs, analysis, the calibration fits, the linear analysis, Markdown, gnuplot figures.
add_library(tra_paper
  paper/analysis.cpp
  paper/calibration.cpp
  paper/calibration_text.cpp
  paper/figures.cpp
  paper/linear_section.cpp
  paper/markdown.cpp
  paper/reproduce.cpp
  paper/runs.cpp
)
target_link_libraries(tra_paper PUBLIC tra_core tra_plot tra_fit tra_linear)
target_link_libraries(tra_paper PRIVATE Eigen3::Eigen)  # paper/analysis.cpp

# Robustness Monte Carlo (`tra montecarlo`): sampling, runs on threads and
# MPI ranks, streaming statistics, checkpoints, replay, report.
add_library(tra_montecarlo
  montecarlo/accumulate.cpp
  montecarlo/bootstrap.cpp
  montecarlo/command.cpp
  montecarlo/crosscheck.cpp
  montecarlo/distribution.cpp
  montecarlo/engine.cpp
  montecarlo/exceedance.cpp
  montecarlo/included.cpp
  montecarlo/merge.cpp
  montecarlo/random.cpp
  montecarlo/replay.cpp
  montecarlo/report.cpp
  montecarlo/report_data.cpp
  montecarlo/report_doc.cpp
  montecarlo/report_figures.cpp
  montecarlo/report_findings.cpp
  montecarlo/report_method.cpp
  montecarlo/report_sections.cpp
  montecarlo/rules.cpp
  montecarlo/run.cpp
  montecarlo/sampler.cpp
  montecarlo/sobol.cpp
  montecarlo/stats.cpp
  montecarlo/study.cpp
  montecarlo/subset.cpp
  montecarlo/summary.cpp
)
target_link_libraries(tra_montecarlo PUBLIC tra_core tra_plot tra_parallel)

# Gain optimisation with NLopt (`tra optimize`, `tra pareto`): problem,
# objective over scenarios x seeds, NLopt driver, outputs, Pareto front.
add_library(tra_optimize
  optimize/checkpoint.cpp
  optimize/commands.cpp
  optimize/crosscheck.cpp
  optimize/convergence.cpp
  optimize/driver.cpp
  optimize/figures.cpp
  optimize/findings.cpp
  optimize/gains.cpp
  optimize/heldout.cpp
  optimize/heldout_set.cpp
  optimize/margins.cpp
  optimize/objective.cpp
  optimize/options.cpp
  optimize/output.cpp
  optimize/pareto.cpp
  optimize/pareto_study.cpp
  optimize/problem.cpp
  optimize/readme.cpp
  optimize/report_data.cpp
  optimize/run.cpp
  optimize/setup.cpp
  optimize/validation.cpp
)
target_link_libraries(tra_optimize PUBLIC tra_core tra_plot tra_montecarlo)  # montecarlo: the robust objective's sampler
target_link_libraries(tra_optimize PRIVATE tra_linear)  # optimize/margins.cpp: the loop linearised by linear/
target_link_libraries(tra_optimize PRIVATE tra_parallel)  # optimize/objective.cpp: the ranks share the evaluations
target_link_libraries(tra_optimize PRIVATE NLopt::nlopt)  # optimize/driver.cpp

# Worst case of a Monte Carlo study's uncertainty set (`tra worstcase`): a
# design over the [uncertain] box, NLopt's global search, local polishes and a
# space-filling check (search.cpp on any objective, worstcase.cpp on the model).
add_library(tra_worstcase
  worstcase/search.cpp
  worstcase/worstcase.cpp
  worstcase/output.cpp
  worstcase/command.cpp
)
target_link_libraries(tra_worstcase PUBLIC tra_core tra_montecarlo)
target_link_libraries(tra_worstcase PRIVATE NLopt::nlopt)

add_library(tra_cli
  cli/command_line.cpp
  cli/suggestions.cpp
  cli/commands.cpp
  cli/exit_codes.cpp
  cli/fit_command.cpp
  cli/help.cpp
  cli/linearize_command.cpp
  cli/montecarlo_command.cpp
  cli/optimize_command.cpp
  cli/pareto_command.cpp
  cli/ranks.cpp
  cli/reproduce_command.cpp
  cli/simulate_command.cpp
  cli/version.cpp
  cli/worstcase_command.cpp
)
target_link_libraries(tra_cli PUBLIC tra_core tra_parallel tra_paper tra_montecarlo tra_optimize tra_fit tra_linear
                              tra_worstcase)
target_link_libraries(tra_cli PUBLIC Boost::program_options)  # the command lines (cli/command_line.hpp, cli/help.hpp)
target_link_libraries(tra_cli PRIVATE Eigen3::Eigen)  # cli/version.cpp names Eigen's version
# The git revision of `tra --version`, written at every build (the file
# changes only when the revision does).
add_custom_target(tra_revision
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/generated/cli/revision.hpp
          -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/revision.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/cli/revision.hpp
  COMMENT "tra's git revision")
add_dependencies(tra_cli tra_revision)
target_include_directories(tra_cli PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)

add_executable(tra cli/main.cpp)
target_link_libraries(tra PRIVATE tra_cli)

# `cmake --install BUILD --prefix P`: the program, the libraries with their
# headers and a CMake package (find_package(tra) gives tra::tra_core, ...),
# and the built-in studies in P/share/tra/studies, where the installed tra
# looks for them (cli::StudiesDir).
set(TRA_INSTALLED_LIBRARIES tra_base tra_requirements tra_core tra_parallel tra_plot tra_fit tra_linear tra_paper
                             tra_montecarlo tra_optimize tra_worstcase tra_cli)
install(TARGETS tra ${TRA_INSTALLED_LIBRARIES} EXPORT traTargets
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tra
        FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY ${PROJECT_SOURCE_DIR}/studies/ DESTINATION ${CMAKE_INSTALL_DATADIR}/tra/studies)
install(EXPORT traTargets NAMESPACE tra:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tra)
set(TRA_BUILT_WITH_MPI ${MPI_CXX_FOUND})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/traConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/traConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tra)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/traConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/traConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/traConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/tra)

# The Python module `tra` (docs/python.md), in BUILD/python; installed into
# PREFIX/TRA_PYTHON_INSTALL_DIR.
if(TRA_PYTHON_MODULE)
  # The libraries go into a shared object.
  set_target_properties(${TRA_INSTALLED_LIBRARIES} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  pybind11_add_module(tra_python MODULE NO_EXTRAS python/module.cpp)  # no LTO: the libraries are built without
  set_target_properties(tra_python PROPERTIES OUTPUT_NAME tra LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
  target_link_libraries(tra_python PRIVATE tra_cli)
  target_compile_definitions(tra_python PRIVATE TRA_SOURCE_STUDIES="${PROJECT_SOURCE_DIR}/studies")
  set(TRA_PYTHON_INSTALL_DIR
      "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages"
      CACHE STRING "Where cmake --install puts the Python module tra, under the prefix")
  install(TARGETS tra_python LIBRARY DESTINATION ${TRA_PYTHON_INSTALL_DIR})
endif()
