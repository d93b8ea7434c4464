# Thin, safe layers over SUNDIALS CVODE and NLopt.
include(${PROJECT_SOURCE_DIR}/cmake/SlvsLibrary.cmake)
slvs_library(solvers)
target_link_libraries(slvs_solvers PUBLIC slvs_model SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
                                          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
                                          NLopt::nlopt_cxx)
