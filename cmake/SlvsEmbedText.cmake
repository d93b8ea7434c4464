# slvs_embed_text(<target> <input file> <C++ function name> [INLINE <module file>]): compiles the
# text of <input file> into <target> as `std::string_view <function name>()` (a fully qualified
# name, e.g. slvs::cli::plot_script, or "slvs::inline scenario::name" for an inline namespace), so
# the binary carries it byte for byte and the source stays one file.
#
# INLINE (a Python module, e.g. apps/plot_common.py): the input's one import of that module,
# `from <module> import NAMES` (NAMES on one line, or in parentheses over several), is replaced by
# the module's text, so the embedded script needs no file beside it. Every other byte is kept.
function(slvs_embed_text target input function)
  cmake_parse_arguments(PARSE_ARGV 3 ARG "" "INLINE" "")
  get_filename_component(stem ${input} NAME)
  set(output ${CMAKE_CURRENT_BINARY_DIR}/embedded_${stem}.cpp)
  string(REGEX MATCH "^(.*)::([^:]+)$" _ "${function}")
  set(namespace "${CMAKE_MATCH_1}")
  set(name ${CMAKE_MATCH_2})
  add_custom_command(
    OUTPUT ${output}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${input} -DOUTPUT=${output} "-DNAMESPACE=${namespace}"
            -DNAME=${name} "-DINLINE=${ARG_INLINE}"
            -P ${PROJECT_SOURCE_DIR}/cmake/SlvsEmbedTextScript.cmake
    DEPENDS ${input} ${ARG_INLINE} ${PROJECT_SOURCE_DIR}/cmake/SlvsEmbedTextScript.cmake
    COMMENT "Embedding ${stem}" VERBATIM)
  target_sources(${target} PRIVATE ${output})
endfunction()
