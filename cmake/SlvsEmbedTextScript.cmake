# Writes OUTPUT, a C++ file defining NAMESPACE::NAME() returning the bytes of INPUT.
file(READ ${INPUT} content HEX)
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
