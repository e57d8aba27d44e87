# A project of its own that uses the installed optimizer as its users would:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<prefix> && cmake --build build && build/paper_grasp
# HANDRIG_VERSION and HANDRIG_COMPONENT let install_consumer_test.py check the refusals.
cmake_minimum_required(VERSION 3.25)
project(gfo_consumer LANGUAGES CXX)
set(HANDRIG_VERSION "" CACHE STRING "the version asked of find_package(handrig)")
set(HANDRIG_COMPONENT gfo CACHE STRING "the component asked of find_package(handrig)")
find_package(handrig ${HANDRIG_VERSION} REQUIRED COMPONENTS ${HANDRIG_COMPONENT})
add_executable(paper_grasp paper_grasp.cpp)
target_link_libraries(paper_grasp PRIVATE handrig::gfo)
