# A program outside the tra tree that uses the installed package: configured,
# built and run by the install test (tests/install/check_install.cmake).
cmake_minimum_required(VERSION 3.18)
project(tra_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(tra 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE tra::tra_core)
