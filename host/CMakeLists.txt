# host/: drives the kernels (scene assembly, geometry, time loop, I/O).
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(mixstress_host INTERFACE)
target_include_directories(mixstress_host INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(mixstress_host INTERFACE mixstress_kernels fmt::fmt ${HDF5_C_LIBRARIES})

# Provenance for run files.
execute_process(COMMAND git rev-parse --short HEAD WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE MIXSTRESS_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT MIXSTRESS_GIT_REVISION)
  set(MIXSTRESS_GIT_REVISION "unknown")
endif()
target_compile_definitions(mixstress_host INTERFACE MIXSTRESS_GIT_REVISION="${MIXSTRESS_GIT_REVISION}"
                           MIXSTRESS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
