# Command-line tools. Each examples/*.cpp with a main is one executable of the same name.
file(GLOB SAGE_ICP_EXAMPLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(source ${SAGE_ICP_EXAMPLE_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE sage_icp::sage_icp)
  target_compile_options(${name} PRIVATE ${SAGE_ICP_WARNINGS})
endforeach()
