# The servo system (truth vs the controller's model), its closed loops, simulation, trajectories.
include(${PROJECT_SOURCE_DIR}/cmake/SlvsLibrary.cmake)
slvs_library(servo)
target_link_libraries(slvs_servo PUBLIC slvs_scenario slvs_solvers)
