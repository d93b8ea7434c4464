cmake_minimum_required(VERSION 3.25)
project(slvs VERSION 0.1.0 DESCRIPTION "Visual servoing with structured light: analysis and verification"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(SLVS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SLVS_BUILD_BENCH "Build the Google Benchmark programs" ON)
# Sanitized builds (scripts/sanitize.sh, docs/testing.md): every target with ASan and UBSan.
option(SLVS_SANITIZE "Build every target with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# libFuzzer harnesses (tests/fuzz, scripts/fuzz.sh): clang only; implies SLVS_SANITIZE and adds
# coverage instrumentation to every target (inert in programs that do not link libFuzzer).
option(SLVS_BUILD_FUZZ "Build the libFuzzer harnesses (clang)" OFF)
if(SLVS_SANITIZE OR SLVS_BUILD_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SLVS_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SLVS_BUILD_FUZZ needs clang++ (libFuzzer), got ${CMAKE_CXX_COMPILER_ID}")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

include(GNUInstallDirs)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(SUNDIALS 6 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
# Debian ships NLopt's C and C++ builds under one package name: take the C++ one (nlopt.hpp and
# the C++-only algorithms), NLopt::nlopt_cxx.
find_package(NLopt 2.7 REQUIRED CONFIG PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/cmake/nlopt_cxx
             NO_DEFAULT_PATH)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d structured_light)
# CSDP (semidefinite programming, solvers/sdp.hpp): Debian's libsdp-dev has no CMake or pkg-config
# files. libsdp.so carries its own BLAS/LAPACK dependencies.
find_path(SLVS_CSDP_INCLUDE_DIR csdp/declarations.h)
find_library(SLVS_CSDP_LIBRARY sdp)
if(NOT SLVS_CSDP_INCLUDE_DIR OR NOT SLVS_CSDP_LIBRARY)
  message(FATAL_ERROR "slvs::solvers needs CSDP (<csdp/declarations.h> and libsdp): install the "
                      "Debian package libsdp-dev")
endif()

# In-tree code includes <slvs/model/...>; the build tree gets include/slvs -> source root,
# the install tree gets include/slvs/<folder>/ with the same layout.
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/include)
file(CREATE_LINK ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/include/slvs SYMBOLIC)

add_compile_options($<$<COMPILE_LANGUAGE:CXX>:-Wall> $<$<COMPILE_LANGUAGE:CXX>:-Wextra>)

# The libraries, in dependency order (README.md, "Layout"): each folder is one library slvs::<folder>.
add_subdirectory(model)
add_subdirectory(solvers)
add_subdirectory(scenario)
add_subdirectory(io)
add_subdirectory(servo)
add_subdirectory(vision)
add_subdirectory(coded)
add_subdirectory(parallel)
add_subdirectory(analysis)
add_subdirectory(verify)
add_subdirectory(checker)
# slvs::slvs: every library (what the CLI, the tests and the benchmarks link).
add_library(slvs_all INTERFACE)
add_library(slvs::slvs ALIAS slvs_all)
set_target_properties(slvs_all PROPERTIES EXPORT_NAME slvs)
target_link_libraries(slvs_all INTERFACE slvs_vision slvs_coded slvs_analysis slvs_verify slvs_checker)
install(TARGETS slvs_all EXPORT slvsTargets)
add_subdirectory(apps)

if(SLVS_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SLVS_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SLVS_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()

# Package for find_package(slvs).
include(CMakePackageConfigHelpers)
install(EXPORT slvsTargets NAMESPACE slvs:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slvs)
configure_package_config_file(cmake/slvsConfig.cmake.in ${PROJECT_BINARY_DIR}/slvsConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slvs)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/slvsConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/slvsConfig.cmake ${PROJECT_BINARY_DIR}/slvsConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/slvs)
