find_package(GTest REQUIRED)
find_package(tomlplusplus REQUIRED)

# One helper registers every test: each test binary sets its own thread
# count (tests/test_support.hpp), and ctest runs them one at a time per core.
# OMP_WAIT_POLICY=PASSIVE: two tests on 2 threads each share the 2 cores
# under ctest -j2, and libgomp's default spin-wait at each barrier then
# burns the time slice the other test's thread needs (test_rod_restart and
# test_rod_motion together: 91 s spinning against 7 s passive, and past the
# 600 s timeout on a CI machine).
# `mixstress_test(name LABELS long)`: a test that runs whole binaries, long
# scenes or VTK; the sanitizer build builds (target unit_tests) and runs the
# others (ctest -LE long, .ci/run).
add_custom_target(unit_tests)
function(mixstress_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "LABELS")
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE mixstress_host GTest::gtest GTest::gtest_main mixstress_warnings tomlplusplus::tomlplusplus)
  add_test(NAME ${name} COMMAND ${name})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE" TIMEOUT 600)
  if(arg_LABELS)
    set_tests_properties(${name} PROPERTIES LABELS "${arg_LABELS}")
  else()
    add_dependencies(unit_tests ${name})
  endif()
endfunction()

# Render tests also link render/ (libOSMesa first, the GLX shims exported).
function(mixstress_render_test name)
  mixstress_test(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE mixstress_render)
endfunction()

mixstress_test(test_impact)
mixstress_test(test_hertz)
mixstress_test(test_friction)
mixstress_test(test_coulomb_slip)
mixstress_test(test_float_bed)
mixstress_test(test_conservation)
mixstress_test(test_neighbors)
mixstress_test(test_contact_history)
mixstress_test(test_integrate)
mixstress_test(test_rigid_rotation)
mixstress_test(test_rod_inertia)
mixstress_test(test_rods)
mixstress_test(test_rod_hertz)
mixstress_test(test_rod_restart)
mixstress_test(test_output_check)
mixstress_test(test_rod_motion)
mixstress_test(test_rod_box)
mixstress_test(test_pair_lane_io)
mixstress_test(test_rod_lanes)
mixstress_test(test_pile)
mixstress_test(test_determinism)
mixstress_test(test_input_errors)
mixstress_test(test_wall_geometry)
mixstress_test(test_capsule_geometry)
mixstress_test(test_capsule_walls)
# The a = 0 capsule is compared with the sphere kernels to the bit: under
# -ffp-contract=fast Clang places FMAs per inlining context, so a sphere
# kernel differs from itself in the last bits between two call sites (~10 %
# of pairs), and GCC 12's SLP vectoriser fuses rotations into fmaddsub
# whatever -ffp-contract says. Without either, the same expressions on the
# same operands give the same bits.
set_source_files_properties(test_capsule_geometry.cpp test_capsule_walls.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=on;$<$<CXX_COMPILER_ID:GNU>:-fno-tree-slp-vectorize>")
mixstress_test(test_scene_keys)
mixstress_test(test_restart)
mixstress_test(test_half_turn)
mixstress_test(test_file_errors)
mixstress_test(test_xdmf)
mixstress_test(test_ticks)
mixstress_test(test_agitated_bed LABELS long)
# Debian's python3 (not a python3 earlier on PATH), with h5py from scripts/install-deps.sh.
target_compile_definitions(test_agitated_bed PRIVATE MIXSTRESS_PYTHON3="/usr/bin/python3"
                                                     MIXSTRESS_READ_RUN_PY="${PROJECT_SOURCE_DIR}/scripts/examples/read_run.py")
mixstress_test(test_measurement)
mixstress_test(test_estimators)
mixstress_test(test_static_stress)
mixstress_test(test_refusals LABELS long)
target_compile_definitions(test_refusals PRIVATE MIXSTRESS_AGITATED_BED="$<TARGET_FILE:agitated_bed>"
                           MIXSTRESS_BENCH_MIXER="$<TARGET_FILE:bench_mixer>" MIXSTRESS_RENDER_RUN="$<TARGET_FILE:render_run>")
add_dependencies(test_refusals agitated_bed bench_mixer render_run)
mixstress_render_test(test_render_image LABELS long)
mixstress_render_test(test_render_file LABELS long)
mixstress_render_test(test_static_plot LABELS long)
target_compile_definitions(test_render_file PRIVATE MIXSTRESS_RENDER_RUN="$<TARGET_FILE:render_run>")
add_dependencies(test_render_file render_run)
# The guard against the wrong link order: glvnd's libOpenGL and VTK first,
# OSMesa last.
find_package(VTK 9.1 REQUIRED COMPONENTS RenderingOpenGL2 IOImage)
find_package(OpenGL REQUIRED COMPONENTS OpenGL)
find_library(MIXSTRESS_OSMESA_LIBRARY OSMesa REQUIRED)
add_executable(test_render_link_order test_render_link_order.cpp ${PROJECT_SOURCE_DIR}/render/offscreen_window.cpp)
target_link_libraries(test_render_link_order PRIVATE mixstress_host OpenGL::OpenGL VTK::RenderingOpenGL2 VTK::IOImage ${MIXSTRESS_OSMESA_LIBRARY}
                      ${CMAKE_DL_LIBS} GTest::gtest GTest::gtest_main mixstress_warnings)
target_link_options(test_render_link_order PRIVATE "LINKER:--dynamic-list=${PROJECT_SOURCE_DIR}/render/glx_exports.list")
add_test(NAME test_render_link_order COMMAND test_render_link_order)
set_tests_properties(test_render_link_order PROPERTIES ENVIRONMENT "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=PASSIVE")
set_tests_properties(test_render_link_order PROPERTIES LABELS long)

# The binary refuses bad flags with a message naming the flag, and leaves no
# output file behind.
add_test(NAME agitated_bed_bad_flag
         COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:agitated_bed> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bad_flag_run.h5
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/bad_flag.cmake)
set_tests_properties(agitated_bed_bad_flag PROPERTIES LABELS long)

# rod_box refuses bad flags by name and leaves no --csv file.
add_test(NAME rod_box_bad_flag
         COMMAND ${CMAKE_COMMAND} -DBIN=$<TARGET_FILE:rod_box> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/rod_box_bad_flag.csv
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/rod_box_bad_flag.cmake)
set_tests_properties(rod_box_bad_flag PROPERTIES LABELS long)
mixstress_test(test_rod_internal_loads)
mixstress_test(test_rod_stress_sampling)
mixstress_test(test_weibull_fit)
mixstress_test(test_rod_study)
mixstress_test(test_stability)
find_package(Eigen3 REQUIRED NO_MODULE)
target_link_libraries(test_rod_internal_loads PRIVATE Eigen3::Eigen)
mixstress_test(test_rod_mixer LABELS long)
target_compile_definitions(test_rod_mixer PRIVATE MIXSTRESS_ROD_MIXER="$<TARGET_FILE:rod_mixer>")
add_dependencies(test_rod_mixer rod_mixer)
mixstress_test(test_bed_study LABELS long)
target_compile_definitions(test_bed_study PRIVATE MIXSTRESS_AGITATED_BED="$<TARGET_FILE:agitated_bed>"
                                                  MIXSTRESS_STUDIES_DIR="${PROJECT_SOURCE_DIR}/scenarios/studies")
add_dependencies(test_bed_study agitated_bed)
mixstress_test(test_extremes LABELS long)
target_compile_definitions(test_extremes PRIVATE MIXSTRESS_AGITATED_BED="$<TARGET_FILE:agitated_bed>"
                           MIXSTRESS_ROD_MIXER="$<TARGET_FILE:rod_mixer>")
add_dependencies(test_extremes agitated_bed rod_mixer)
mixstress_test(test_energy_drift LABELS long)
