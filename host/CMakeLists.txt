# host/: drives the kernels (scene assembly, geometry, time loop, I/O).
add_library(mixstress_host INTERFACE)
target_link_libraries(mixstress_host INTERFACE mixstress_kernels fmt::fmt)
