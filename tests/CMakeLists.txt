find_package(GTest REQUIRED)
include(GoogleTest)
# One executable per tests/test_*.cpp, so the suite builds in parallel.
file(GLOB slvs_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(source ${slvs_test_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE slvs_all GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json)
  target_compile_definitions(${name} PRIVATE SLVS_EXECUTABLE="$<TARGET_FILE:slvs>"
                                             SLVS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # The tests run the slvs CLI too; the fuzzing regressions call the library only.
  if(NOT name STREQUAL "test_fuzz_regressions")
    add_dependencies(${name} slvs)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# find_package(slvs) from an install tree, used by a separate project.
add_test(NAME InstallAndFindPackage
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(InstallAndFindPackage PROPERTIES TIMEOUT 600)

# Taylor models are used (and so tested) with -frounding-math.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/test_taylor.cpp PROPERTIES COMPILE_OPTIONS -frounding-math)
# They are also tested over MPFI (the checker's): MPFI's headers and libraries.
target_include_directories(test_taylor PRIVATE ${SLVS_MPFI_INCLUDE_DIR})
target_link_libraries(test_taylor PRIVATE ${SLVS_MPFI_LIBRARY} ${SLVS_MPFR_LIBRARY} ${SLVS_GMP_LIBRARY})

# ---- h3-numbers: the Taylor-model oracle and the studies check (self-contained block) ----------
# test_taylor_oracle: Taylor models over FastInterval need -frounding-math (their contract), and
# MpfiInterval and the MPFR oracle need MPFI, MPFR and GMP.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/test_taylor_oracle.cpp
                            PROPERTIES COMPILE_OPTIONS -frounding-math)
target_include_directories(test_taylor_oracle PRIVATE ${SLVS_MPFI_INCLUDE_DIR})
target_link_libraries(test_taylor_oracle PRIVATE ${SLVS_MPFI_LIBRARY} ${SLVS_MPFR_LIBRARY}
                                                 ${SLVS_GMP_LIBRARY})
# The quick studies of results/ re-run and compared with the committed numbers
# (scripts/check_studies.sh --quick: demo, the robustness sweeps, the cheap layout runs).
add_test(NAME CheckQuickStudies
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_studies.sh --quick ${PROJECT_BINARY_DIR})
set_tests_properties(CheckQuickStudies PROPERTIES TIMEOUT 600)

# The independent checker includes only what checker/README.md lists (its boundary with the
# certifier); the script names any include outside it.
add_test(NAME CheckerIncludeBoundary
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_checker_boundary.sh ${PROJECT_SOURCE_DIR})

# Every interval header refuses -ffast-math (the guard in verify/interval_num_traits.hpp).
add_test(NAME IntervalHeadersRefuseFastMath
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/check_fast_math_guard.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CXX_COMPILER})
