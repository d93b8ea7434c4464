# Output directories (staged, atomic, owned by slvs), CSV helpers, the plotting stack.
include(${PROJECT_SOURCE_DIR}/cmake/SlvsLibrary.cmake)
slvs_library(io)
target_link_libraries(slvs_io PUBLIC slvs_model)
