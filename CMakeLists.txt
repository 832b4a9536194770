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
# Off by default so a newer compiler's new warnings do not block a user; CI
# (.ci/run) turns it on for Clang and GCC.
option(MIXSTRESS_WERROR "Treat warnings as errors in the project's own targets" OFF)
# The loops without hand-written AVX-512 (kernels/simd.hpp): the path a GPU
# port copies and the one a machine without AVX-512 runs.
option(MIXSTRESS_PORTABLE_KERNELS "Build the portable kernel loops even where AVX-512 is available" OFF)
# AddressSanitizer + UndefinedBehaviorSanitizer on everything built here
# (CI: a Debug build running the unit tests, ctest -LE long).
option(MIXSTRESS_SANITIZE "Build with -fsanitize=address,undefined" OFF)

find_package(OpenMP REQUIRED)
find_package(fmt REQUIRED)

add_library(mixstress_warnings INTERFACE)
target_compile_options(mixstress_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wno-unknown-pragmas)
if(MIXSTRESS_WERROR)
  target_compile_options(mixstress_warnings INTERFACE -Werror)
endif()
if(MIXSTRESS_SANITIZE)
  # -O1 even in Debug: at -O0 Clang contracts no a*b+c into FMA, so the
  # AVX-512 paths (explicit FMAs) no longer give the portable loops' bits
  # (test_integrate); -O1 also keeps the sanitized tests a few minutes.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

# kernels/: header-only, no I/O.
add_library(mixstress_kernels INTERFACE)
target_include_directories(mixstress_kernels INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(mixstress_kernels INTERFACE OpenMP::OpenMP_CXX)
if(MIXSTRESS_NATIVE)
  # The sanitizer build (Debug) too, so it checks the AVX-512 paths.
  target_compile_options(mixstress_kernels INTERFACE $<$<OR:$<CONFIG:Release>,$<BOOL:${MIXSTRESS_SANITIZE}>>:-march=native>)
endif()
# No errno from sqrt (lets it inline as one instruction); contract a*b+c into
# FMA. Neither changes results between thread counts: the same code runs
# whatever the team size.
target_compile_options(mixstress_kernels INTERFACE -fno-math-errno -fno-trapping-math -ffp-contract=fast)
if(MIXSTRESS_PORTABLE_KERNELS)
  target_compile_definitions(mixstress_kernels INTERFACE MIXSTRESS_PORTABLE_KERNELS)
endif()

add_subdirectory(host)
add_subdirectory(render)
add_subdirectory(scenarios)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
