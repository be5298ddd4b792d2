cmake_minimum_required(VERSION 3.18)
project(tra VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TRA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TRA_BUILD_TESTS "Build the GoogleTest suite" ON)

if(TRA_SANITIZE)
  # -O1 (after the build type's -O2, so it wins): the sanitizers' own advice, and half the compile time of
  # -O2 for the same findings. -g1 (after the build type's -g): line tables only, so every report still
  # names file and line, at two thirds of the compile time and half the object size of full -g. The
  # test programs themselves build at -O0 (tests/CMakeLists.txt).
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
endif()
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
add_compile_options(-Wall -Wextra -Wpedantic)

find_package(SUNDIALS 6.4 REQUIRED COMPONENTS cvodes nvecserial sunmatrixdense sunlinsoldense sunnonlinsolfixedpoint sunnonlinsolnewton)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(NLopt 2.7 REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Threads REQUIRED)
# xsimd (header-only) for the vector kernels of sim.lanes; without it the
# lanes run a portable kernel (the same numbers, no vector registers).
find_package(xsimd 8 CONFIG)
# MPI is optional: `tra montecarlo` splits its runs over mpirun's ranks when
# it was found (Debian: libopenmpi-dev), and runs on one process without it.
option(TRA_WITH_MPI "Use MPI for tra montecarlo when it is found" ON)
if(TRA_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
endif()

# The Python module `tra` (src/python): built when Python's headers and
# pybind11 are found, not under TRA_SANITIZE (a sanitized module would need the
# sanitizer runtime preloaded into python).
option(TRA_PYTHON "Build the Python module tra when Python3 Development and pybind11 are found" ON)
# The interpreter: Python3_EXECUTABLE when given; otherwise the first python3 that imports NumPy (the
# module's arrays need it at run time), the one on PATH before the system's /usr/bin/python3, into
# which Debian's python3-numpy installs. So a python3 ahead on PATH without NumPy (pyenv, a venv)
# does not take the build and the tests away from the packages that were installed for them.
if(NOT Python3_EXECUTABLE)
  find_program(TRA_PATH_PYTHON3 NAMES python3 NO_CACHE)
  foreach(candidate IN ITEMS ${TRA_PATH_PYTHON3} /usr/bin/python3)
    if(EXISTS "${candidate}")
      execute_process(COMMAND "${candidate}" -c "import numpy" RESULT_VARIABLE TRA_NO_NUMPY OUTPUT_QUIET ERROR_QUIET)
      if(TRA_NO_NUMPY EQUAL 0)
        set(Python3_EXECUTABLE "${candidate}" CACHE FILEPATH "The python3 the module is built for and the tests run with")
        break()
      endif()
    endif()
  endforeach()
endif()
set(TRA_PYTHON_MODULE OFF)
if(TRA_PYTHON AND TRA_SANITIZE)
  message(STATUS "Python module tra: not built under TRA_SANITIZE")
elseif(TRA_PYTHON)
  find_package(Python3 COMPONENTS Interpreter Development)
  if(Python3_Development_FOUND)
    find_package(pybind11 CONFIG)
  endif()
  if(Python3_Development_FOUND AND pybind11_FOUND)
    set(TRA_PYTHON_MODULE ON)
    message(STATUS "Python module tra: built for ${Python3_EXECUTABLE} (${Python3_VERSION})")
  else()
    message(STATUS "Python module tra: not built (needs Python3 Development and pybind11: "
                   "apt-get install python3-dev pybind11-dev)")
  endif()
endif()

add_subdirectory(src)

if(TRA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
