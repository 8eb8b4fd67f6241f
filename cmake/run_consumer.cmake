# cmake -DSOURCE=<consumer dir> -DBUILD=<build dir> [-DPREFIX=<install prefix>] [-DPROJECT_BUILD=<dir>]
#       [-DSAGE_ICP_SOURCE=<checkout>] -P run_consumer.cmake
# Installs sage_icp (when PREFIX is given), then configures, builds and runs a consumer project.
file(REMOVE_RECURSE ${BUILD})
set(args -S ${SOURCE} -B ${BUILD} -DCMAKE_BUILD_TYPE=Release)
if(PREFIX)
  file(REMOVE_RECURSE ${PREFIX})
  execute_process(COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BUILD} --prefix ${PREFIX}
                  RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "install failed: ${rc}")
  endif()
  list(APPEND args -DCMAKE_PREFIX_PATH=${PREFIX})
endif()
if(SAGE_ICP_SOURCE)
  list(APPEND args -DSAGE_ICP_SOURCE=${SAGE_ICP_SOURCE})
endif()
foreach(step "${CMAKE_COMMAND};${args}" "${CMAKE_COMMAND};--build;${BUILD};-j2" "${BUILD}/consumer")
  execute_process(COMMAND ${step} RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "'${step}' failed: ${rc}")
  endif()
endforeach()
