cmake_minimum_required(VERSION 3.25)
project(handrig VERSION 0.1.0 LANGUAGES CXX)

# One switch per top-level part, so a part can be built and tested alone while another is being
# worked on. The dependency direction is fixed by the order below and by each target's links:
# controllers know no CAN, plant models know no controller, nothing depends on rig.
option(HANDRIG_WITH_CONTROLLERS "Build controllers/ (optimizer, control law)" ON)
option(HANDRIG_WITH_DRIVERS "Build drivers/ (SocketCAN, protocol, device nodes)" ON)
option(HANDRIG_WITH_PLANT_MODELS "Build plant_models/ (ODE + SUNDIALS emulated hand)" ON)
option(HANDRIG_WITH_RIG "Build rig/ (experiments, recorder, reports)" ON)
option(HANDRIG_WITH_VCAN_TESTS "Build vcan_tests/ (tests on a real SocketCAN bus)" ON)
option(HANDRIG_WERROR "Treat compiler warnings as errors" OFF)
option(HANDRIG_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# Off by default: -march=native makes Eigen's alignment, part of the optimizer's ABI, depend on the
# CPU (docs/gfo.md, "Using the optimizer in another project"); measured, it gains at most ~14 %.
option(HANDRIG_NATIVE "Optimize for the build machine's CPU (-march=native); the installed library then fits only users built with the same -march" OFF)
option(HANDRIG_WITH_BENCHMARKS "Build the benchmarks with the default target (they stay buildable by name)" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
include(HandrigOptions)

enable_testing()
include(GoogleTest)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# Debian's python3-* packages are visible only to the system interpreter.
set(HANDRIG_PYTHON /usr/bin/python3 CACHE FILEPATH "Python with Debian's numpy/cvxopt/matplotlib/can")

# Leaf libraries shared by the parts below (kinematics, the hand's description, SUNDIALS handles).
add_subdirectory(common)
if(HANDRIG_WITH_DRIVERS)
  add_subdirectory(drivers)
endif()
if(HANDRIG_WITH_CONTROLLERS)
  add_subdirectory(controllers)
endif()
if(HANDRIG_WITH_PLANT_MODELS)
  add_subdirectory(plant_models)
endif()
if(HANDRIG_WITH_RIG)
  add_subdirectory(rig)
endif()
if(HANDRIG_WITH_VCAN_TESTS AND HANDRIG_WITH_DRIVERS)
  add_subdirectory(vcan_tests)
endif()

# The benchmarks are programs run by hand for docs/ figures, not tests: a build that only runs the
# tests (the sanitizer build of tools/test.sh) leaves them out of its default target.
if(NOT HANDRIG_WITH_BENCHMARKS)
  foreach(bench gfo_micro_bench manipulation_cycle_bench hand_plant_bench hand_emulator_bench
                controller_cycle_bench canopen_codec_bench vcan_bench)
    if(TARGET ${bench})
      set_target_properties(${bench} PROPERTIES EXCLUDE_FROM_ALL TRUE)
    endif()
  endforeach()
endif()
