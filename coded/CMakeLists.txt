# Coded structured light: the projector, patterns (generation and decoding), rendering of projected
# patterns, triangulation and scans (docs/coded_light.md).
include(${PROJECT_SOURCE_DIR}/cmake/SlvsLibrary.cmake)
slvs_library(coded)
target_link_libraries(slvs_coded PUBLIC slvs_vision ${OpenCV_LIBS})
target_include_directories(slvs_coded SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
