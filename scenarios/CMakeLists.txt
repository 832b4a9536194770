find_package(CLI11 CONFIG REQUIRED)

add_executable(bench_mixer bench_mixer.cpp)
target_link_libraries(bench_mixer PRIVATE mixstress_host CLI11::CLI11 mixstress_warnings)

find_package(spdlog REQUIRED)
find_package(tomlplusplus REQUIRED)
add_executable(agitated_bed agitated_bed.cpp)
target_link_libraries(agitated_bed PRIVATE mixstress_host mixstress_render CLI11::CLI11 spdlog::spdlog tomlplusplus::tomlplusplus mixstress_warnings)

# Pictures of a finished run (render/: VTK on OSMesa, no X server).
add_executable(render_run render_run.cpp)
target_link_libraries(render_run PRIVATE mixstress_render CLI11::CLI11 mixstress_warnings)

# Rods poured into a box: solid fraction, contacts, order; rod-steps/s.
add_executable(rod_box rod_box.cpp)
target_link_libraries(rod_box PRIVATE mixstress_host CLI11::CLI11 mixstress_warnings)

# Rods stirred in a vertical-axis mixer: internal loads and beam stresses.
add_executable(rod_mixer rod_mixer.cpp rod_mixer_pictures.cpp rod_mixer_study.cpp)
target_link_libraries(rod_mixer PRIVATE mixstress_host mixstress_render CLI11::CLI11 mixstress_warnings)

# Wall time of the rods' pictures (capsule glyphs), e.g. 10,000 rods.
add_executable(bench_rod_render bench_rod_render.cpp)
target_link_libraries(bench_rod_render PRIVATE mixstress_host mixstress_render CLI11::CLI11 mixstress_warnings)

# The largest stable time step at the extremes of the contact law.
add_executable(stability_map stability_map.cpp)
target_link_libraries(stability_map PRIVATE mixstress_host CLI11::CLI11 mixstress_warnings)
