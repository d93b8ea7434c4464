include(${PROJECT_SOURCE_DIR}/cmake/SlvsInstallHeaders.cmake)
file(GLOB slvs_solvers_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(slvs_solvers STATIC ${slvs_solvers_sources})
add_library(slvs::solvers ALIAS slvs_solvers)
set_target_properties(slvs_solvers PROPERTIES EXPORT_NAME solvers)
target_link_libraries(slvs_solvers PUBLIC slvs_model SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
                                          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared
                                          NLopt::nlopt_cxx)
install(TARGETS slvs_solvers EXPORT slvsTargets)
slvs_install_headers(solvers)
