# handrig_rig_canopen_tools: the people's CANopen tools behind `rig sdo`, `rig nmt` and
# `rig scan`: argument parsing, value formatting and the tools themselves over any can::Channel
# (rig/cli/canopen_command.cpp adds the command line and the SocketCAN channel).
add_library(handrig_rig_canopen_tools STATIC src/canopen_tools.cpp)
add_library(handrig::rig_canopen_tools ALIAS handrig_rig_canopen_tools)
target_include_directories(handrig_rig_canopen_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_rig_canopen_tools PUBLIC handrig::can handrig::canopen_codec
                                                PRIVATE handrig::nodes handrig::build_options)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  handrig_add_gtest(rig_canopen_tools_test SOURCES tests/test_canopen_tools.cpp
                    LIBS handrig::rig_canopen_tools)
endif()
