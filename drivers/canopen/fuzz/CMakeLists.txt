# A separate CMake project that builds the protocol's libFuzzer targets with clang++
# (-fsanitize=fuzzer,address,undefined). The main build (g++) drives it through ExternalProject
# when it finds clang++ (drivers/canopen/CMakeLists.txt); it can also be built alone:
#   cmake -S drivers/canopen/fuzz -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build-fuzz && build-fuzz/fuzz_joint_feedback -max_total_time=10 build-fuzz/seeds
cmake_minimum_required(VERSION 3.25)
project(handrig_canopen_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "the fuzzers need clang++ (libFuzzer); set CMAKE_CXX_COMPILER=clang++")
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

set(CANOPEN_DIR ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=undefined
               -fno-omit-frame-pointer)

# The codecs, instrumented for coverage but without libFuzzer's main.
add_library(canopen_codec_fuzzing STATIC
  ${CANOPEN_DIR}/src/ids.cpp
  ${CANOPEN_DIR}/src/nmt.cpp
  ${CANOPEN_DIR}/src/sync.cpp
  ${CANOPEN_DIR}/src/emcy.cpp
  ${CANOPEN_DIR}/src/joint_controller.cpp
  ${CANOPEN_DIR}/src/force_torque.cpp
  ${CANOPEN_DIR}/src/tactile.cpp
  ${CANOPEN_DIR}/src/sdo.cpp
  ${CANOPEN_DIR}/src/object_dictionary.cpp
  ${CANOPEN_DIR}/src/sdo_server.cpp
  ${CANOPEN_DIR}/src/sdo_client.cpp
  ${CANOPEN_DIR}/src/device_dictionary.cpp)
target_include_directories(canopen_codec_fuzzing PUBLIC ${CANOPEN_DIR}/include
                                                        ${CANOPEN_DIR}/../can/include)
target_compile_options(canopen_codec_fuzzing PUBLIC ${SANITIZERS} -fsanitize=fuzzer-no-link
                                                    -Wall -Wextra -Wconversion)
target_link_options(canopen_codec_fuzzing PUBLIC -fsanitize=address,undefined)

set(HANDRIG_CANOPEN_FUZZERS nmt heartbeat sync emcy joint_command joint_feedback
    force_torque_sample force_torque_command tactile identify sdo sdo_server sdo_client)
foreach(fuzzer ${HANDRIG_CANOPEN_FUZZERS})
  add_executable(fuzz_${fuzzer} fuzz_${fuzzer}.cpp)
  target_link_libraries(fuzz_${fuzzer} PRIVATE canopen_codec_fuzzing)
  target_link_options(fuzz_${fuzzer} PRIVATE -fsanitize=fuzzer)
endforeach()

# The device nodes (drivers/nodes) over their dictionaries and SDO servers: the nodes' sources
# on the instrumented codecs, the hardware doubles of the nodes' unit tests.
set(NODES_DIR ${CANOPEN_DIR}/../nodes)
add_executable(fuzz_device_nodes fuzz_device_nodes.cpp
  ${NODES_DIR}/src/device_node.cpp
  ${NODES_DIR}/src/joint_controller_node.cpp
  ${NODES_DIR}/src/force_torque_node.cpp
  ${NODES_DIR}/src/tactile_node.cpp)
target_include_directories(fuzz_device_nodes PRIVATE ${NODES_DIR}/include ${NODES_DIR}/tests)
target_link_libraries(fuzz_device_nodes PRIVATE canopen_codec_fuzzing)
target_link_options(fuzz_device_nodes PRIVATE -fsanitize=fuzzer)

# The seed corpus: the unit tests' golden frames, converted at build time. The converter checks
# every seed against the codecs, built plainly here: it runs at build time, not under the fuzzer.
add_library(canopen_codec_plain STATIC
  ${CANOPEN_DIR}/src/ids.cpp
  ${CANOPEN_DIR}/src/nmt.cpp
  ${CANOPEN_DIR}/src/sync.cpp
  ${CANOPEN_DIR}/src/emcy.cpp
  ${CANOPEN_DIR}/src/joint_controller.cpp
  ${CANOPEN_DIR}/src/force_torque.cpp
  ${CANOPEN_DIR}/src/tactile.cpp
  ${CANOPEN_DIR}/src/sdo.cpp
  ${CANOPEN_DIR}/src/object_dictionary.cpp
  ${CANOPEN_DIR}/src/sdo_server.cpp
  ${CANOPEN_DIR}/src/sdo_client.cpp)
target_include_directories(canopen_codec_plain PUBLIC ${CANOPEN_DIR}/include
                                                      ${CANOPEN_DIR}/../can/include)
add_executable(make_seed_corpus make_seed_corpus.cpp)
target_link_libraries(make_seed_corpus PRIVATE canopen_codec_plain)
target_compile_options(make_seed_corpus PRIVATE -Wall -Wextra -Wconversion)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/seeds/.stamp
  COMMAND ${CMAKE_COMMAND} -E rm -rf ${CMAKE_CURRENT_BINARY_DIR}/seeds
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/seeds
  COMMAND make_seed_corpus ${CMAKE_CURRENT_SOURCE_DIR}/seeds.txt ${CMAKE_CURRENT_BINARY_DIR}/seeds
  COMMAND ${CMAKE_COMMAND} -E touch ${CMAKE_CURRENT_BINARY_DIR}/seeds/.stamp
  DEPENDS make_seed_corpus ${CMAKE_CURRENT_SOURCE_DIR}/seeds.txt)
add_custom_target(seed_corpus ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/seeds/.stamp)
