# Analyses of the servo loop: equilibria, local stability, sweeps, basins, layout optimisation.
include(${PROJECT_SOURCE_DIR}/cmake/SlvsLibrary.cmake)
slvs_library(analysis)
target_link_libraries(slvs_analysis PUBLIC slvs_servo slvs_parallel)
