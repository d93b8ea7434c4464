# Writes OUTPUT, a C++ file defining NAMESPACE::NAME() returning the bytes of INPUT; with INLINE
# (a Python module file), INPUT's line `from <module> import ...` (continued to its closing
# parenthesis when it opens one) is replaced by the bytes of INLINE (cmake/SlvsEmbedText.cmake).
if(INLINE STREQUAL "")
  file(READ ${INPUT} content HEX)
else()
  file(READ ${INPUT} text)
  file(READ ${INLINE} module)
  get_filename_component(module_name ${INLINE} NAME_WE)
  set(marker "from ${module_name} import ")
  string(FIND "${text}" "\n${marker}" at)
  string(FIND "${text}" "\n${marker}" last REVERSE)
  if(at EQUAL -1 OR NOT at EQUAL last)
    message(FATAL_ERROR "${INPUT}: needs exactly one line starting with '${marker}' "
                        "(where ${INLINE} is inlined)")
  endif()
  math(EXPR at "${at} + 1")
  string(SUBSTRING "${text}" 0 ${at} head)
  string(SUBSTRING "${text}" ${at} -1 rest)
  string(FIND "${rest}" "\n" end)
  string(SUBSTRING "${rest}" 0 ${end} line)
  if(line MATCHES "\\(" AND NOT line MATCHES "\\)")
    string(FIND "${rest}" ")" end)
    string(SUBSTRING "${rest}" ${end} -1 after)
    string(FIND "${after}" "\n" eol)
    math(EXPR end "${end} + ${eol}")
  endif()
  if(end EQUAL -1)
    message(FATAL_ERROR "${INPUT}: the import of ${module_name} does not end with a newline")
  endif()
  math(EXPR end "${end} + 1")
  string(SUBSTRING "${rest}" ${end} -1 tail)
  string(HEX "${head}${module}${tail}" content)
endif()
string(LENGTH "${content}" hex_length)
math(EXPR size "${hex_length} / 2")
string(REGEX REPLACE "([0-9a-f][0-9a-f])" "'\\\\x\\1'," bytes "${content}")
file(WRITE ${OUTPUT}
     "// Generated from ${INPUT} by cmake/SlvsEmbedTextScript.cmake; do not edit.\n"
     "#include <string_view>\n"
     "namespace ${NAMESPACE} {\n"
     "namespace { constexpr char kText[${size} + 1] = {${bytes} '\\0'}; }\n"
     "std::string_view ${NAME}() { return {kText, ${size}}; }\n"
     "}  // namespace ${NAMESPACE}\n")
