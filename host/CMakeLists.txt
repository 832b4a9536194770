# host/: drives the kernels (scene assembly, geometry, time loop, I/O).
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(mixstress_host INTERFACE)
target_include_directories(mixstress_host INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(mixstress_host INTERFACE mixstress_kernels fmt::fmt ${HDF5_C_LIBRARIES})

# Provenance for run files: the revision at build time (cmake/git_revision.cmake).
set(MIXSTRESS_REVISION_HEADER ${CMAKE_BINARY_DIR}/generated/mixstress_git_revision.hpp)
add_custom_target(mixstress_git_revision_header
                  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${MIXSTRESS_REVISION_HEADER} -P
                          ${CMAKE_SOURCE_DIR}/cmake/git_revision.cmake
                  BYPRODUCTS ${MIXSTRESS_REVISION_HEADER}
                  COMMENT "git revision")
add_library(mixstress_revision STATIC git_revision.cpp)
add_dependencies(mixstress_revision mixstress_git_revision_header)
target_include_directories(mixstress_revision PRIVATE ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(mixstress_host INTERFACE mixstress_revision)
target_compile_definitions(mixstress_host INTERFACE MIXSTRESS_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
