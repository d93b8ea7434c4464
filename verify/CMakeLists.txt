# Certification (docs/certify.md): interval arithmetic (Boost.Interval, header-only), Taylor
# models, the interval servo loop, the certifier. Every source needs -frounding-math, so that no
# bound is constant-folded in round-to-nearest.
include(${PROJECT_SOURCE_DIR}/cmake/SlvsLibrary.cmake)
find_path(SLVS_BOOST_INTERVAL_DIR boost/numeric/interval.hpp)
if(NOT SLVS_BOOST_INTERVAL_DIR)
  message(FATAL_ERROR "certification needs Boost.Interval (libboost-dev)")
endif()
slvs_library(verify)
target_link_libraries(slvs_verify PUBLIC slvs_analysis nlohmann_json::nlohmann_json)
target_compile_options(slvs_verify PRIVATE -frounding-math)
find_package(OpenMP COMPONENTS CXX)
if(OpenMP_CXX_FOUND)
  target_link_libraries(slvs_verify PRIVATE OpenMP::OpenMP_CXX)
endif()
