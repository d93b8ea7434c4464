include(${PROJECT_SOURCE_DIR}/cmake/SlvsInstallHeaders.cmake)
file(GLOB slvs_analysis_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(slvs_analysis STATIC ${slvs_analysis_sources})
add_library(slvs::analysis ALIAS slvs_analysis)
set_target_properties(slvs_analysis PROPERTIES EXPORT_NAME analysis)
target_link_libraries(slvs_analysis PUBLIC slvs_sim)
install(TARGETS slvs_analysis EXPORT slvsTargets)
slvs_install_headers(analysis)
# Point analyses (sweep, basin): OpenMP threads; MPI processes when an MPI is installed.
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(slvs_analysis PRIVATE OpenMP::OpenMP_CXX)
endif()
set(MPI_CXX_SKIP_MPICXX ON)
find_package(MPI COMPONENTS CXX)
if(MPI_CXX_FOUND)
  target_compile_definitions(slvs_analysis PRIVATE SLVS_HAVE_MPI)
  target_link_libraries(slvs_analysis PRIVATE MPI::MPI_CXX)
endif()
# Certification (docs/certify.md). Interval arithmetic (Boost.Interval, header-only in
# /usr/include) needs -frounding-math wherever bounds are computed, so that no bound is
# constant-folded in round-to-nearest; the independent checker links MPFI, MPFR and GMP.
find_path(SLVS_BOOST_INTERVAL_DIR boost/numeric/interval.hpp)
find_path(SLVS_MPFI_INCLUDE_DIR mpfi.h)
find_library(SLVS_MPFI_LIBRARY mpfi)
find_library(SLVS_MPFR_LIBRARY mpfr)
find_library(SLVS_GMP_LIBRARY gmp)
if(NOT SLVS_BOOST_INTERVAL_DIR OR NOT SLVS_MPFI_INCLUDE_DIR OR NOT SLVS_MPFI_LIBRARY OR NOT SLVS_MPFR_LIBRARY
   OR NOT SLVS_GMP_LIBRARY)
  message(FATAL_ERROR "certification needs Boost.Interval (libboost-dev) and MPFI/MPFR/GMP (libmpfi-dev)")
endif()
target_include_directories(slvs_analysis PRIVATE ${SLVS_MPFI_INCLUDE_DIR})
target_link_libraries(slvs_analysis PRIVATE ${SLVS_MPFI_LIBRARY} ${SLVS_MPFR_LIBRARY} ${SLVS_GMP_LIBRARY}
                                            nlohmann_json::nlohmann_json)
file(GLOB slvs_certify_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/interval*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/certify*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/lyapunov*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/mpfi*.cpp)
set_source_files_properties(${slvs_certify_sources} PROPERTIES COMPILE_OPTIONS -frounding-math)
# For cmake/slvsConfig.cmake.in (find_dependency(MPI) when the installed slvs::analysis needs it).
set(SLVS_HAVE_MPI ${MPI_CXX_FOUND} CACHE INTERNAL "slvs::analysis links MPI::MPI_CXX")
