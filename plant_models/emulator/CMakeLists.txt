# handrig_emulator: the emulated devices of the hand. The device nodes of drivers/nodes bound
# to one shared HandPlant through their hardware interfaces, frame-level fault decorators, the
# fault schedule and the events log. ODE and SUNDIALS stay behind handrig::hand_plant.
add_library(handrig_emulator STATIC
  src/faults.cpp
  src/event_log.cpp
  src/fault_channel.cpp
  src/plant_bindings.cpp
  src/hand_emulator.cpp)
add_library(handrig::emulator ALIAS handrig_emulator)
target_include_directories(handrig_emulator PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(Threads REQUIRED)
target_link_libraries(handrig_emulator
  PUBLIC handrig::nodes handrig::hand_plant Threads::Threads
  PRIVATE handrig::build_options)
target_compile_features(handrig_emulator PUBLIC cxx_std_20)

if(BUILD_TESTING OR NOT DEFINED BUILD_TESTING)
  # In process, on the VirtualBus, with BusMaster and the proxies of drivers/nodes as controller.
  foreach(unit faults fault_channel emulator_bus emulator_faults emulator_real_time emulator_alloc)
    # The allocation test replaces malloc for its process: not in the sanitizer build.
    if(unit STREQUAL "emulator_alloc" AND HANDRIG_SANITIZE)
      continue()
    endif()
    handrig_add_gtest(emulator_test_${unit} SOURCES tests/test_${unit}.cpp LIBS handrig::emulator)
    target_include_directories(emulator_test_${unit} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  endforeach()
  if(TARGET emulator_test_emulator_alloc)
    target_link_libraries(emulator_test_emulator_alloc PRIVATE handrig::malloc_counter)
  endif()
endif()

# The lockstep benchmark (master + proxies + emulator on the in-process bus): not a test.
add_executable(hand_emulator_bench bench/emulator_bench.cpp)
target_link_libraries(hand_emulator_bench PRIVATE handrig::emulator handrig::build_options)
target_include_directories(hand_emulator_bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/tests)
