# handrig_rig_emulate: `rig emulate`'s library: the YAML configuration of the emulated hand (the
# one place it is read) and the runner (SocketCAN interfaces, time modes, signals, control input).
find_package(yaml-cpp REQUIRED)
add_library(handrig_rig_emulate STATIC src/emulate_config.cpp src/emulate_runner.cpp)
add_library(handrig::rig_emulate ALIAS handrig_rig_emulate)
target_include_directories(handrig_rig_emulate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_rig_emulate
  PUBLIC handrig::emulator
  PRIVATE handrig::rig_loop handrig::rig_record handrig::rig_support yaml-cpp handrig::build_options)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  handrig_add_gtest(rig_emulate_config_test SOURCES tests/test_emulate_config.cpp LIBS handrig::rig_emulate)
  target_compile_definitions(rig_emulate_config_test PRIVATE
    HANDRIG_EMULATE_EXAMPLE="${CMAKE_CURRENT_SOURCE_DIR}/examples/hand.yaml")
endif()
