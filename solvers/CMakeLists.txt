# Thin, safe layers over SUNDIALS CVODE, NLopt and CSDP.
include(${PROJECT_SOURCE_DIR}/cmake/SlvsLibrary.cmake)
slvs_library(solvers)
target_link_libraries(slvs_solvers PUBLIC slvs_model SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
                                          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
                                          NLopt::nlopt_cxx)
# CSDP's headers are needed by sdp.cpp only; the installed static library links libsdp by its path
# (like the checker's MPFI).
target_include_directories(slvs_solvers PRIVATE ${SLVS_CSDP_INCLUDE_DIR})
target_link_libraries(slvs_solvers PRIVATE ${SLVS_CSDP_LIBRARY})
