# Runs agitated_bed with bad input (expect_refused.cmake).
set(OUT_FLAG --output)
include(${CMAKE_CURRENT_LIST_DIR}/expect_refused.cmake)

file(REMOVE ${OUT})
expect_refused("--rpm" --rpm -5)
expect_refused("--bed-mass-kg" --bed-mass-kg 0)
expect_refused("--no-such-flag" --no-such-flag 1)
expect_refused("--d-med-mm" --d-med-mm abc)
set(SCENE ${OUT}.bad.toml)
file(WRITE ${SCENE} "[impeller]\nrpm = 78\nspeed_rpm = 5\n")
expect_refused("unknown key impeller.speed_rpm" --scene ${SCENE})
file(REMOVE ${SCENE})
message(STATUS "bad flags and a bad scene file refused, nothing written")
