# libFuzzer harnesses for the KITTI and .pcd / .ply readers, the pipeline, the ONNX segmenter's
# config reader and sage_icp_kitti's --config-file reader (clang only). Two ways to build:
#   standalone:        cmake -S tests/fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++
#   from the project:  add_subdirectory(tests/fuzz) under an option (needs a clang build)
# .ci/fuzz.sh builds them standalone, generates seed corpora from ../shared/data and runs each
# harness for a bounded time. Every harness is instrumented with ASan + UBSan (-fno-sanitize-
# recover: any UB aborts, so libFuzzer keeps the input as a crash) and LeakSanitizer.
cmake_minimum_required(VERSION 3.16)

if(NOT TARGET sage_icp::sage_icp)
  project(sage_icp_fuzz LANGUAGES CXX)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
  endif()
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  find_package(nanoflann REQUIRED)
  find_package(tsl-robin-map REQUIRED)
  # The library's headers straight from the source tree; no OpenMP: every harness runs the
  # pipeline single-threaded (num_threads = 1), as libFuzzer expects of its target.
  add_library(sage_icp_fuzz_headers INTERFACE)
  target_compile_features(sage_icp_fuzz_headers INTERFACE cxx_std_17)
  target_include_directories(sage_icp_fuzz_headers INTERFACE
                             ${CMAKE_CURRENT_SOURCE_DIR}/../../include)
  target_link_libraries(sage_icp_fuzz_headers INTERFACE
                        Eigen3::Eigen nanoflann::nanoflann tsl::robin_map)
  set(SAGE_ICP_FUZZ_LIBRARY sage_icp_fuzz_headers)
else()
  set(SAGE_ICP_FUZZ_LIBRARY sage_icp::sage_icp)
endif()

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "sage_icp fuzzers need clang (libFuzzer); skipped with ${CMAKE_CXX_COMPILER_ID}")
  return()
endif()

set(SAGE_ICP_FUZZ_SANITIZERS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all
                             -fno-omit-frame-pointer)
set(SAGE_ICP_FUZZERS fuzz_kitti_scan fuzz_kitti_labels fuzz_kitti_poses fuzz_kitti_calib
                     fuzz_kitti_times fuzz_kitti_sequence fuzz_pcd fuzz_ply fuzz_kiss_icp
                     fuzz_sage_icp fuzz_segmenter_config fuzz_config_file)
foreach(name IN LISTS SAGE_ICP_FUZZERS)
  add_executable(${name} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
  target_link_libraries(${name} PRIVATE ${SAGE_ICP_FUZZ_LIBRARY})
  target_compile_options(${name} PRIVATE ${SAGE_ICP_FUZZ_SANITIZERS} -g -Wall -Wextra -Werror)
  target_link_options(${name} PRIVATE ${SAGE_ICP_FUZZ_SANITIZERS})
endforeach()
# The segmenter example's config reader is header-only and needs no OpenCV, only yaml-cpp (Debian
# libyaml-cpp-dev; not instrumented: the harness checks what the reader makes of its output).
find_package(yaml-cpp CONFIG REQUIRED)
target_include_directories(fuzz_segmenter_config PRIVATE
                           ${CMAKE_CURRENT_SOURCE_DIR}/../../examples/onnx_segmenter/include)
if(TARGET yaml-cpp::yaml-cpp)
  set(SAGE_ICP_FUZZ_YAML yaml-cpp::yaml-cpp)
else()
  set(SAGE_ICP_FUZZ_YAML yaml-cpp)  # 0.7 (Debian 12)
endif()
target_link_libraries(fuzz_segmenter_config PRIVATE ${SAGE_ICP_FUZZ_YAML})
# sage_icp_kitti's --config-file reader: yaml-cpp too.
target_include_directories(fuzz_config_file PRIVATE
                           ${CMAKE_CURRENT_SOURCE_DIR}/../../examples/tool_support)
target_link_libraries(fuzz_config_file PRIVATE ${SAGE_ICP_FUZZ_YAML})
add_custom_target(sage_icp_fuzzers DEPENDS ${SAGE_ICP_FUZZERS})
