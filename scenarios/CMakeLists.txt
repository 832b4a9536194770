find_package(CLI11 CONFIG REQUIRED)

add_executable(bench_mixer bench_mixer.cpp)
target_link_libraries(bench_mixer PRIVATE mixstress_host CLI11::CLI11 mixstress_warnings)
