cmake_minimum_required(VERSION 3.20)
project(mixstress VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MIXSTRESS_NATIVE "Optimise for the build machine (-march=native)" ON)

find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)

add_library(mixstress_warnings INTERFACE)
target_compile_options(mixstress_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unknown-pragmas)

# kernels/: header-only, no I/O.
add_library(mixstress_kernels INTERFACE)
target_include_directories(mixstress_kernels INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mixstress_kernels INTERFACE OpenMP::OpenMP_CXX)
if(MIXSTRESS_NATIVE)
  target_compile_options(mixstress_kernels INTERFACE $<$<CONFIG:Release>:-march=native>)
endif()
# No errno from sqrt (lets it inline as one instruction); contract a*b+c into
# FMA. Neither changes results between thread counts: the same code runs
# whatever the team size.
target_compile_options(mixstress_kernels INTERFACE -fno-math-errno -fno-trapping-math -ffp-contract=fast)

add_subdirectory(host)
add_subdirectory(render)
add_subdirectory(scenarios)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
