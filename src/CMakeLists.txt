add_library(tra_core
  model/params.cpp
  model/noise.cpp
  model/plant.cpp
  metrics/metrics.cpp
  sim/cvode.cpp
  sim/simulator.cpp
  io/options.cpp
  io/study.cpp
  io/output.cpp
)
target_include_directories(tra_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tra_core PUBLIC
  SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense
  SUNDIALS::sunnonlinsolfixedpoint SUNDIALS::sunnonlinsolnewton
  Eigen3::Eigen NLopt::nlopt Boost::program_options nlohmann_json::nlohmann_json Threads::Threads)

add_library(tra_cli cli/commands.cpp)
target_link_libraries(tra_cli PUBLIC tra_core)
target_compile_definitions(tra_cli PRIVATE TRA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(tra cli/main.cpp)
target_link_libraries(tra PRIVATE tra_cli)
