# host/: drives the kernels (scene assembly, geometry, time loop, I/O).
find_package(HDF5 REQUIRED COMPONENTS C)
add_library(mixstress_host INTERFACE)
target_include_directories(mixstress_host INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(mixstress_host INTERFACE mixstress_kernels fmt::fmt ${HDF5_C_LIBRARIES})
