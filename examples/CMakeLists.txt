# Command-line tools. Each examples/*.cpp with a main is one executable of the same name.

# Configuration files (sage_icp_kitti --config-file, the ONNX model's config.yaml): yaml-cpp is
# required by the tools, never by the header-only library.
find_package(yaml-cpp CONFIG QUIET)
if(NOT yaml-cpp_FOUND)
  message(FATAL_ERROR "sage_icp: the command-line tools need yaml-cpp for their configuration "
                      "files: install it (Debian/Ubuntu: apt-get install libyaml-cpp-dev), or "
                      "configure with -DSAGE_ICP_BUILD_EXAMPLES=OFF (the library needs no yaml-cpp)")
endif()
add_library(sage_icp_yaml_config INTERFACE)
target_include_directories(sage_icp_yaml_config INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/tool_support)
if(TARGET yaml-cpp::yaml-cpp)  # yaml-cpp >= 0.8
  target_link_libraries(sage_icp_yaml_config INTERFACE sage_icp::sage_icp yaml-cpp::yaml-cpp)
else()                         # 0.7 (Debian 12) names its target yaml-cpp
  target_link_libraries(sage_icp_yaml_config INTERFACE sage_icp::sage_icp yaml-cpp)
endif()

file(GLOB SAGE_ICP_EXAMPLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${SAGE_ICP_EXAMPLE_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE sage_icp::sage_icp sage_icp_tool_support)
  target_compile_options(${name} PRIVATE ${SAGE_ICP_WARNINGS})
endforeach()

option(SAGE_ICP_BUILD_ONNX_SEGMENTER "Build the OpenCV-DNN segmenter example (needs OpenCV)" ON)
if(SAGE_ICP_BUILD_ONNX_SEGMENTER)
  add_subdirectory(onnx_segmenter)
endif()
find_package(nlohmann_json 3 REQUIRED)  # Debian nlohmann-json3-dev: sage_icp_kitti's metrics.json
target_link_libraries(sage_icp_kitti PRIVATE nlohmann_json::nlohmann_json sage_icp_yaml_config)
if(TARGET sage_icp_onnx_segmenter)
  target_link_libraries(sage_icp_kitti PRIVATE sage_icp_onnx_segmenter)
  target_compile_definitions(sage_icp_kitti PRIVATE SAGE_ICP_HAVE_ONNX_SEGMENTER=1)
endif()

# cmake --install: the tools into <prefix>/bin. OPTIONAL: a build of only some targets (the
# README's demo) installs the tools it built.
install(TARGETS sage_icp_kitti sage_icp_eval RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} OPTIONAL)
