# handrig_rig_resolve: a manipulation experiment (as rig/experiment reads it) resolved into the
# typed configurations of the parts that run it: the grasp controller's (the same on the bus and
# in process), the initial contacts given to the fingers, and the in-process run's plant and
# loop. The one translation of the experiment file's settings; `rig control`'s node
# configuration and `rig run`'s emulator file start from it.
add_library(handrig_rig_resolve STATIC src/resolve.cpp)
add_library(handrig::rig_resolve ALIAS handrig_rig_resolve)
target_include_directories(handrig_rig_resolve PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_rig_resolve
  PUBLIC handrig::rig_experiment handrig::rig_loop handrig::grasp_controller
  PRIVATE handrig::gfo handrig::canopen_codec yaml-cpp handrig::build_options)
target_compile_features(handrig_rig_resolve PUBLIC cxx_std_20)
