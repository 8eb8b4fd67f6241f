# A user's project vendoring sage_icp with FetchContent. Built and run by the test suite, which
# points SAGE_ICP_SOURCE at this checkout; a real project would give GIT_REPOSITORY and GIT_TAG.
cmake_minimum_required(VERSION 3.16)
project(consumer_fetchcontent LANGUAGES CXX)
include(FetchContent)
set(SAGE_ICP_SOURCE "" CACHE PATH "sage_icp checkout to vendor")
FetchContent_Declare(sage_icp SOURCE_DIR ${SAGE_ICP_SOURCE})
FetchContent_MakeAvailable(sage_icp)
if(TARGET sage_icp_tests OR TARGET sage_icp_kitti)
  message(FATAL_ERROR "vendoring sage_icp must not build its tests or tools")
endif()
add_executable(consumer ../consumer_find_package/main.cpp)
target_link_libraries(consumer PRIVATE sage_icp::sage_icp)
