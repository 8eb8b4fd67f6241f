# A user's project against an installed sage_icp (find_package). Built and run by the test suite.
cmake_minimum_required(VERSION 3.16)
project(consumer_find_package LANGUAGES CXX)
find_package(sage_icp 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE sage_icp::sage_icp)
