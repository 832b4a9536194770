# Runs rod_box with bad input (expect_refused.cmake).
set(OUT_FLAG --csv)
include(${CMAKE_CURRENT_LIST_DIR}/expect_refused.cmake)

file(REMOVE ${OUT})
expect_refused("--aspect-ratio" --aspect-ratio 0.5)
expect_refused("--aspect-ratio" --aspect-ratio nan)
expect_refused("--rods" --rods 1.5)
expect_refused("--friction" --friction -1)
expect_refused("--restitution" --restitution 0)
expect_refused("--threads" --threads 1,x)
expect_refused("--engine spheres" --engine spheres --aspect-ratio 3)
expect_refused("box side" --box-mm 5 --aspect-ratio 3)
