include(${PROJECT_SOURCE_DIR}/cmake/SlvsInstallHeaders.cmake)
# slvs_library(<folder>): the static library slvs_<folder> (alias slvs::<folder>) from the .cpp files
# of <folder>, exported and installed with its headers under include/slvs/<folder>/.
function(slvs_library folder)
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/*.cpp)
  add_library(slvs_${folder} STATIC ${sources})
  add_library(slvs::${folder} ALIAS slvs_${folder})
  set_target_properties(slvs_${folder} PROPERTIES EXPORT_NAME ${folder})
  install(TARGETS slvs_${folder} EXPORT slvsTargets)
  slvs_install_headers(${folder})
endfunction()
