# libFuzzer harnesses (SLVS_BUILD_FUZZ=ON, clang only; the root CMakeLists.txt instruments every
# target for coverage, ASan and UBSan). One executable per fuzz_*.cpp; scripts/fuzz.sh runs them.
file(GLOB slvs_fuzz_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(source ${slvs_fuzz_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE slvs_all)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
