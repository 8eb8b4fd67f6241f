# examples/onnx_segmenter: a sage_icp::Segmenter running an ONNX range-image network through
# OpenCV's DNN module. Optional: skipped (with a message) when OpenCV's core + dnn are not found,
# so the header-only library and the rest of the project never depend on them.
#
# Inside the sage_icp build: add_subdirectory(onnx_segmenter) from examples/CMakeLists.txt.
# Standalone, against an installed sage_icp: cmake -S examples/onnx_segmenter -B build-onnx
cmake_minimum_required(VERSION 3.16)
if(NOT TARGET sage_icp::sage_icp)
  project(sage_icp_onnx_segmenter LANGUAGES CXX)
  find_package(sage_icp REQUIRED)
endif()

include(GNUInstallDirs)
find_package(OpenCV QUIET COMPONENTS core dnn)
if(NOT OpenCV_FOUND)
  message(STATUS "sage_icp: OpenCV (core, dnn) not found, skipping examples/onnx_segmenter "
                 "(Debian: apt-get install libopencv-dev)")
  return()
endif()
message(STATUS "sage_icp: building examples/onnx_segmenter with OpenCV ${OpenCV_VERSION}")

add_library(sage_icp_onnx_segmenter STATIC ${CMAKE_CURRENT_SOURCE_DIR}/src/onnx_segmenter.cpp)
target_include_directories(sage_icp_onnx_segmenter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# The model's config.yaml (segmenter_config.hpp, included by the public header): yaml-cpp.
find_package(yaml-cpp CONFIG REQUIRED)  # Debian libyaml-cpp-dev
if(TARGET yaml-cpp::yaml-cpp)
  set(SAGE_ICP_ONNX_YAML yaml-cpp::yaml-cpp)
else()
  set(SAGE_ICP_ONNX_YAML yaml-cpp)  # 0.7 (Debian 12)
endif()
target_link_libraries(sage_icp_onnx_segmenter PUBLIC sage_icp::sage_icp ${SAGE_ICP_ONNX_YAML}
                      PRIVATE ${OpenCV_LIBS})
target_include_directories(sage_icp_onnx_segmenter SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(sage_icp_onnx_segmenter PRIVATE ${SAGE_ICP_WARNINGS})
# Where the committed model is, for the tests and the tools' defaults.
target_compile_definitions(sage_icp_onnx_segmenter PUBLIC
  SAGE_ICP_ONNX_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/model")

# Labels a sequence, reports inference time per frame and, with ground truth, IoU per class.
add_executable(sage_icp_onnx_segment ${CMAKE_CURRENT_SOURCE_DIR}/sage_icp_onnx_segment.cpp)
target_link_libraries(sage_icp_onnx_segment PRIVATE sage_icp_onnx_segmenter sage_icp_tool_support ${OpenCV_LIBS})
target_include_directories(sage_icp_onnx_segment SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(sage_icp_onnx_segment PRIVATE ${SAGE_ICP_WARNINGS})
install(TARGETS sage_icp_onnx_segment RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
