# The install test: `cmake --install` of this build into PREFIX, then a
# project outside the tree (tests/install/consumer) found the package with
# find_package(tra), built against it and run; the installed tra prints its
# version and, run from a folder without studies/, finds its own.
# Run as: cmake -DBUILD=... -DSRC=... -DPREFIX=... -DCONFIG=... -DSANITIZE=... -P check_install.cmake
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "failed (${status}): ${ARGN}\n${out}\n${err}")
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE "${PREFIX}")
run(${CMAKE_COMMAND} --install "${BUILD}" --prefix "${PREFIX}")
foreach(f bin/tra share/tra/studies/case1.ini share/tra/studies/case2.ini include/tra/sim/simulator.hpp
          include/tra/config/option.hpp lib/cmake/tra/traConfig.cmake lib/cmake/tra/traTargets.cmake)
  if(NOT EXISTS "${PREFIX}/${f}")
    message(FATAL_ERROR "the install lacks ${f}")
  endif()
endforeach()

set(flags "")
if(SANITIZE)
  set(flags "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
endif()
run(${CMAKE_COMMAND} -S "${SRC}/tests/install/consumer" -B "${PREFIX}/consumer-build" "-DCMAKE_PREFIX_PATH=${PREFIX}"
    "-DCMAKE_BUILD_TYPE=${CONFIG}" ${flags})
run(${CMAKE_COMMAND} --build "${PREFIX}/consumer-build")
run("${PREFIX}/consumer-build/consumer" "${PREFIX}/share/tra/studies/case1.ini")
string(STRIP "${out}" consumer_rmse)

# The installed program, from a folder that holds no studies/: the same run agrees bit for bit.
file(MAKE_DIRECTORY "${PREFIX}/elsewhere")
set(ENV{TRA_STUDIES_DIR} "")
run(${CMAKE_COMMAND} -E chdir "${PREFIX}/elsewhere" "${PREFIX}/bin/tra" simulate
    "${PREFIX}/share/tra/studies/case1.ini" --sim.t_end=1 --out run)
file(READ "${PREFIX}/elsewhere/run/summary.json" summary)
string(JSON tra_rmse GET "${summary}" metrics rmse_rad)
if(NOT tra_rmse STREQUAL consumer_rmse)
  message(FATAL_ERROR "the library gives rmse_rad ${consumer_rmse}, the installed tra ${tra_rmse}")
endif()
# The Python module (when built): imported from PREFIX/PYTHON_DIR alone, the same run gives the same RMSE.
# (The script has no semicolon: run() passes its words on as a list.)
if(PYTHON)
  if(NOT EXISTS "${PREFIX}/${PYTHON_DIR}")
    message(FATAL_ERROR "the install lacks the Python module's folder ${PYTHON_DIR}")
  endif()
  run(${CMAKE_COMMAND} -E env "PYTHONPATH=${PREFIX}/${PYTHON_DIR}" "${PYTHON}" -c
      "import json, sys, tra
assert tra.__file__.startswith(sys.argv[1]), tra.__file__
r = tra.simulate(sys.argv[2], sim__t_end=1)['metrics']['rmse_rad']
assert r == json.load(open(sys.argv[3]))['metrics']['rmse_rad'], r
print(tra.__file__, r)"
      "${PREFIX}/${PYTHON_DIR}" "${PREFIX}/share/tra/studies/case1.ini" "${PREFIX}/elsewhere/run/summary.json")
  string(STRIP "${out}" python_module)
  set(python_note "; imported and run: ${python_module}")
endif()
run("${PREFIX}/bin/tra" --version)
if(NOT out MATCHES "^tra [0-9]+\\.[0-9]+\\.[0-9]+ \\(git [^)]+\\)\nSUNDIALS ")
  message(FATAL_ERROR "tra --version printed: ${out}")
endif()
# The built-in studies are found in PREFIX/share/tra/studies.
run(${CMAKE_COMMAND} -E chdir "${PREFIX}/elsewhere" "${PREFIX}/bin/tra" reproduce --no-figures --out paper)
if(NOT EXISTS "${PREFIX}/elsewhere/paper/metrics.csv")
  message(FATAL_ERROR "the installed tra reproduce wrote no metrics.csv")
endif()
message(STATUS "installed, consumed (rmse_rad ${consumer_rmse}${python_note}), versioned and relocated")
