# The independent certificate checker (checker/README.md): MPFI interval arithmetic, its own
# reader, verdicts, claims and refusals. Its include boundary (what it shares with the certifier)
# is listed in checker/README.md and enforced by the ctest CheckerIncludeBoundary.
include(${PROJECT_SOURCE_DIR}/cmake/SlvsLibrary.cmake)
find_path(SLVS_MPFI_INCLUDE_DIR mpfi.h)
find_library(SLVS_MPFI_LIBRARY mpfi)
find_library(SLVS_MPFR_LIBRARY mpfr)
find_library(SLVS_GMP_LIBRARY gmp)
if(NOT SLVS_MPFI_INCLUDE_DIR OR NOT SLVS_MPFI_LIBRARY OR NOT SLVS_MPFR_LIBRARY OR NOT SLVS_GMP_LIBRARY)
  message(FATAL_ERROR "the certificate checker needs MPFI/MPFR/GMP (libmpfi-dev)")
endif()
slvs_library(checker)
target_include_directories(slvs_checker PRIVATE ${SLVS_MPFI_INCLUDE_DIR})
target_link_libraries(slvs_checker PUBLIC slvs_verify
                                   PRIVATE ${SLVS_MPFI_LIBRARY} ${SLVS_MPFR_LIBRARY} ${SLVS_GMP_LIBRARY}
                                           nlohmann_json::nlohmann_json)
target_compile_options(slvs_checker PRIVATE -frounding-math)
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(slvs_checker PRIVATE OpenMP::OpenMP_CXX)
endif()
