# slvs_install_headers(<folder>): installs <folder>/**/*.hpp to include/slvs/<folder>/.
function(slvs_install_headers folder)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${folder}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/slvs/${folder}
          FILES_MATCHING PATTERN "*.hpp")
endfunction()
