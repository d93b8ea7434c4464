# Rendering of camera frames, spot detection and association, the closed loop on images.
include(${PROJECT_SOURCE_DIR}/cmake/SlvsLibrary.cmake)
slvs_library(vision)
target_link_libraries(slvs_vision PUBLIC slvs_servo slvs_io ${OpenCV_LIBS})
target_include_directories(slvs_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
