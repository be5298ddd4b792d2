add_library(tra_core
  base/files.cpp
  base/number.cpp
  base/progress.cpp
  base/text.cpp
  config/command_line.cpp
  config/ini.cpp
  config/option.cpp
  model/options.cpp
  model/params.cpp
  model/noise.cpp
  model/plant.cpp
  metrics/metrics.cpp
  sim/cvode.cpp
  sim/serial_ops.cpp
  sim/dopri5.cpp
  sim/simulator.cpp
  io/study.cpp
  io/output.cpp
  io/csv.cpp
)
target_include_directories(tra_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tra_core PUBLIC
  SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
  SUNDIALS::sunnonlinsolfixedpoint SUNDIALS::sunnonlinsolnewton
  Eigen3::Eigen NLopt::nlopt Boost::program_options nlohmann_json::nlohmann_json Threads::Threads)

# Figures: the gnuplot runner and the one routine that draws a figure into
# its files (the studies' reports all draw through it).
add_library(tra_plot
  plot/figure.cpp
  plot/gnuplot.cpp
)
target_include_directories(tra_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# Parameter fitting (`tra fit`): weighted least squares of simulations
# against data or metric targets with NLopt, the statistics at the optimum,
# the synthetic coverage check.
add_library(tra_fit
  fit/analysis.cpp
  fit/coverage.cpp
  fit/data.cpp
  fit/evaluate.cpp
  fit/figures.cpp
  fit/options.cpp
  fit/output.cpp
  fit/problem.cpp
  fit/run.cpp
  fit/setup.cpp
  fit/solve.cpp
)
target_link_libraries(tra_fit PUBLIC tra_core tra_plot)

# The paper report of `tra reproduce`: runs, analysis, the calibration fits, Markdown, gnuplot figures.
add_library(tra_report
  report/analysis.cpp
  report/calibration.cpp
  report/calibration_text.cpp
  report/figures.cpp
  report/format.cpp
  report/markdown.cpp
  report/reproduce.cpp
  report/runs.cpp
)
target_link_libraries(tra_report PUBLIC tra_core tra_plot tra_fit)

# Robustness Monte Carlo (`tra montecarlo`): sampling, runs on threads and
# MPI ranks, streaming statistics, checkpoints, replay, report.
add_library(tra_montecarlo
  montecarlo/accumulate.cpp
  montecarlo/comm.cpp
  montecarlo/distribution.cpp
  montecarlo/engine.cpp
  montecarlo/random.cpp
  montecarlo/replay.cpp
  montecarlo/report.cpp
  montecarlo/run.cpp
  montecarlo/sampler.cpp
  montecarlo/stats.cpp
  montecarlo/study.cpp
)
target_link_libraries(tra_montecarlo PUBLIC tra_core tra_plot tra_report)
if(MPI_CXX_FOUND)
  target_link_libraries(tra_montecarlo PRIVATE MPI::MPI_CXX)
  # PUBLIC so that the tests know to run the mpirun test, and with what.
  target_compile_definitions(tra_montecarlo PUBLIC TRA_HAVE_MPI=1 TRA_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()

# Gain optimisation with NLopt (`tra optimize`, `tra pareto`): problem,
# objective over scenarios x seeds, NLopt driver, outputs, Pareto front.
add_library(tra_optimize
  optimize/driver.cpp
  optimize/figures.cpp
  optimize/gains.cpp
  optimize/objective.cpp
  optimize/options.cpp
  optimize/output.cpp
  optimize/pareto.cpp
  optimize/pareto_study.cpp
  optimize/problem.cpp
  optimize/readme.cpp
  optimize/run.cpp
  optimize/setup.cpp
)
target_link_libraries(tra_optimize PUBLIC tra_core tra_plot tra_report)

add_library(tra_cli
  cli/commands.cpp
  cli/exit_codes.cpp
  cli/fit_command.cpp
  cli/montecarlo_command.cpp
  cli/optimize_command.cpp
  cli/pareto_command.cpp
  cli/reproduce_command.cpp
  cli/simulate_command.cpp
)
target_link_libraries(tra_cli PUBLIC tra_core tra_report tra_montecarlo tra_optimize tra_fit)
target_compile_definitions(tra_cli PRIVATE TRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(tra cli/main.cpp)
target_link_libraries(tra PRIVATE tra_cli)
