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
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
endforeach()

# The install: the package found and used by a project outside the tree,
# the installed tra finding its studies without the source tree.
add_test(NAME install_and_consume
         COMMAND ${CMAKE_COMMAND} -DBUILD=${CMAKE_BINARY_DIR} -DSRC=${PROJECT_SOURCE_DIR}
                 -DPREFIX=${CMAKE_BINARY_DIR}/install-test -DCONFIG=${CMAKE_BUILD_TYPE} -DSANITIZE=${TRA_SANITIZE}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install/check_install.cmake)
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 900)

# The work-precision benchmark (a program, not timed tests; one smoke test).
add_subdirectory(bench)
