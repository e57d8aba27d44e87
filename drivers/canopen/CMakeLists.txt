# drivers/canopen: the protocol every device of the hand speaks (CANopen flavoured, CiA 301/402),
# as pure codecs of bytes, plus the bus-load calculator. Nothing here opens a socket or reads a
# clock, so the codecs link nothing but the frame type.

# The frame type. drivers/can owns frame.hpp; if its CMakeLists does not (yet) export a target
# for the header alone, provide one here so the codecs need no channel library.
if(NOT TARGET handrig::can_frame)
  add_library(handrig_can_frame INTERFACE)
  add_library(handrig::can_frame ALIAS handrig_can_frame)
  target_include_directories(handrig_can_frame INTERFACE
    ${CMAKE_CURRENT_SOURCE_DIR}/../can/include)
endif()

set(HANDRIG_CANOPEN_CODEC_SOURCES
  src/ids.cpp
  src/nmt.cpp
  src/sync.cpp
  src/emcy.cpp
  src/joint_controller.cpp
  src/force_torque.cpp
  src/tactile.cpp
  src/sdo.cpp
  src/object_dictionary.cpp
  src/sdo_server.cpp
  src/device_dictionary.cpp
  src/sdo_client.cpp)

add_library(handrig_canopen_codec STATIC ${HANDRIG_CANOPEN_CODEC_SOURCES})
add_library(handrig::canopen_codec ALIAS handrig_canopen_codec)
target_include_directories(handrig_canopen_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_canopen_codec PUBLIC handrig::can_frame
                                            PRIVATE handrig::build_options)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  foreach(unit ids nmt sync emcy cia402 joint_controller force_torque tactile sdo sdo_server
          sdo_client)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_${unit}.cpp)
      handrig_add_gtest(canopen_test_${unit}
        SOURCES tests/test_${unit}.cpp
        LIBS handrig::canopen_codec)
    endif()
  endforeach()
  # The SDO server allocates nothing after construction (malloc counted; not under the
  # sanitizers, whose allocator cannot be replaced, so the counter target does not exist there).
  if(TARGET handrig::malloc_counter)
    handrig_add_gtest(canopen_test_sdo_server_alloc SOURCES tests/test_sdo_server_alloc.cpp
                      LIBS handrig::canopen_codec handrig::malloc_counter)
    # The SDO client likewise: its transfer buffer is sized in the constructor, outside the count.
    handrig_add_gtest(canopen_test_sdo_client_alloc SOURCES tests/test_sdo_client_alloc.cpp
                      LIBS handrig::canopen_codec handrig::malloc_counter)
  endif()
  # docs/handrig.dbc is generated from the dictionaries' EDS files (the PDO layouts) and is up to
  # date: a changed mapping that is not regenerated fails here.
  add_test(NAME canopen_dbc_up_to_date
           COMMAND sh -c "${HANDRIG_PYTHON} '${CMAKE_CURRENT_SOURCE_DIR}/tools/generate_dbc.py' '${CMAKE_CURRENT_BINARY_DIR}/handrig.dbc' '${PROJECT_SOURCE_DIR}/docs/eds' && cmp '${CMAKE_CURRENT_BINARY_DIR}/handrig.dbc' '${PROJECT_SOURCE_DIR}/docs/handrig.dbc'")
  # docs/handrig.dbc against the codecs.
  handrig_add_gtest(canopen_test_dbc SOURCES tests/test_dbc.cpp LIBS handrig::canopen_codec)
  target_compile_definitions(canopen_test_dbc PRIVATE
    HANDRIG_DBC_PATH="${PROJECT_SOURCE_DIR}/docs/handrig.dbc")
endif()

# Micro-benchmark of the codecs (not a test: run it by hand, figures in docs/protocol.md).
add_executable(canopen_codec_bench bench/codec_bench.cpp)
target_link_libraries(canopen_codec_bench PRIVATE handrig::canopen_codec benchmark::benchmark
                                                  handrig::build_options)

# ---- Bus-load calculator --------------------------------------------------------------------
find_package(fmt REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)

add_library(handrig_canopen_busload STATIC src/busload.cpp src/busload_yaml.cpp)
add_library(handrig::canopen_busload ALIAS handrig_canopen_busload)
target_include_directories(handrig_canopen_busload PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_canopen_busload PRIVATE fmt::fmt yaml-cpp handrig::build_options)

add_executable(handrig-busload tools/handrig_busload_main.cpp)
target_link_libraries(handrig-busload PRIVATE handrig::canopen_busload fmt::fmt CLI11::CLI11
                                              handrig::build_options)

handrig_add_gtest(canopen_test_busload SOURCES tests/test_busload.cpp
                  LIBS handrig::canopen_busload)
# The worst-case figures against the in-process bus's wire (real stuff bits), on the shipped
# schedules.
handrig_add_gtest(canopen_test_busload_wire SOURCES tests/test_busload_wire.cpp
                  LIBS handrig::canopen_busload handrig::can)
target_compile_definitions(canopen_test_busload_wire PRIVATE
                           HANDRIG_BUSLOAD_CONFIG_DIR="${CMAKE_CURRENT_SOURCE_DIR}/config")
# The shipped example schedules: one bus per finger must be accepted; all devices on one bus at
# 1 kHz is refused (exit status 2), see docs/protocol.md "Bus load".
add_test(NAME canopen_busload_per_finger_accepted
         COMMAND handrig-busload ${CMAKE_CURRENT_SOURCE_DIR}/config/busload_per_finger.yaml)
add_test(NAME canopen_busload_one_bus_refused
         COMMAND handrig-busload ${CMAKE_CURRENT_SOURCE_DIR}/config/busload_one_bus.yaml)
set_tests_properties(canopen_busload_one_bus_refused PROPERTIES WILL_FAIL TRUE)

# ---- EDS files (CiA 306) ---------------------------------------------------------------------
# The writer builds strings, so it is its own library, outside the codecs. `handrig-eds DIR`
# writes docs/eds/*.eds; the tests below fail when the committed files are stale or wrong.
add_library(handrig_canopen_eds STATIC src/eds.cpp)
add_library(handrig::canopen_eds ALIAS handrig_canopen_eds)
target_include_directories(handrig_canopen_eds PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_canopen_eds PUBLIC handrig::canopen_codec PRIVATE handrig::build_options)

add_executable(handrig-eds tools/handrig_eds_main.cpp)
target_link_libraries(handrig-eds PRIVATE handrig::canopen_eds fmt::fmt CLI11::CLI11 handrig::build_options)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  # The committed files parsed back (the test's own INI reader) and compared with the dictionaries.
  handrig_add_gtest(canopen_test_eds SOURCES tests/test_eds.cpp LIBS handrig::canopen_eds)
  target_compile_definitions(canopen_test_eds PRIVATE HANDRIG_EDS_DIR="${PROJECT_SOURCE_DIR}/docs/eds")
  # A dictionary changed without `handrig-eds docs/eds` fails here.
  add_test(NAME canopen_eds_up_to_date COMMAND handrig-eds --check ${PROJECT_SOURCE_DIR}/docs/eds)
  # CiA 306's structure, read by Python's configparser (a parser that owes nothing to the writer).
  add_test(NAME canopen_eds_configparser
           COMMAND ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/check_eds_structure.py
                   ${PROJECT_SOURCE_DIR}/docs/eds)
endif()

# ---- Fuzzing (clang++ and libFuzzer) --------------------------------------------------------
# The main build uses g++; libFuzzer needs clang. When clang++ is found, fuzz/ is built as a
# separate CMake project with it (ExternalProject, part of `all`) and each fuzzer becomes a
# CTest test, label `fuzz`, that runs it for HANDRIG_FUZZ_SECONDS from the golden seed corpus.
# Skip them with `ctest -LE fuzz`; turn them off with -DHANDRIG_CANOPEN_FUZZ=OFF.
find_program(HANDRIG_CLANGXX NAMES clang++ clang++-14 clang++-15 clang++-16)
option(HANDRIG_CANOPEN_FUZZ "Build and run the protocol fuzzers (needs clang++)" ON)
set(HANDRIG_FUZZ_SECONDS 10 CACHE STRING "Seconds each fuzzer runs as a test")
if(HANDRIG_CANOPEN_FUZZ AND HANDRIG_CLANGXX)
  include(ExternalProject)
  set(fuzz_binary_dir ${CMAKE_CURRENT_BINARY_DIR}/fuzz)
  ExternalProject_Add(canopen_fuzzers
    SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/fuzz
    BINARY_DIR ${fuzz_binary_dir}
    CMAKE_ARGS -DCMAKE_CXX_COMPILER=${HANDRIG_CLANGXX} -DCMAKE_BUILD_TYPE=RelWithDebInfo
    CMAKE_GENERATOR ${CMAKE_GENERATOR}
    INSTALL_COMMAND ""
    BUILD_ALWAYS TRUE)
  foreach(fuzzer nmt heartbeat sync emcy joint_command joint_feedback force_torque_sample
          force_torque_command tactile identify sdo sdo_server sdo_client device_nodes)
    add_test(NAME canopen_fuzz_${fuzzer}
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.sh ${fuzz_binary_dir}/fuzz_${fuzzer}
                     ${fuzz_binary_dir}/seeds ${fuzz_binary_dir}/run/${fuzzer}
                     ${HANDRIG_FUZZ_SECONDS})
    set_tests_properties(canopen_fuzz_${fuzzer} PROPERTIES LABELS fuzz
                         TIMEOUT 120)
  endforeach()
elseif(HANDRIG_CANOPEN_FUZZ)
  message(STATUS "handrig canopen: clang++ not found, protocol fuzzers not built")
endif()
