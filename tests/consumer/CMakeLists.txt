# A downstream project that uses an installed slvs through find_package (tests/test_install.sh).
cmake_minimum_required(VERSION 3.25)
project(slvs_consumer LANGUAGES CXX)
find_package(slvs REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE slvs::servo)
