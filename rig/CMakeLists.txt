# rig/: what users run. The `rig` command (cli/) and the libraries behind its subcommands:
#   bus/       with_can_bus.sh: a SocketCAN bus wherever the machine can give one (scripts only)
#   support/   what the rig's programs share: YAML reading, clean stops on signals
#   experiment/  the manipulation experiment file, read in one place (rig run, rig control)
#   loop/      the controller and the plant in one process, without the bus
#   resolve/   the experiment turned into the controller's, the plant's and the loop's configurations, once
#   run/       `rig run` for manipulation experiments: the bus runner, and --in-process
#   emulate/   `rig emulate`: the emulated hand as its own process on the bus
#   control/   `rig control`: the grasp controller as its own process on the bus
#   virtual_bus/  the controller and the emulated hand in one process on the in-process bus
#              with wire timing (`rig run --virtual-bus`)
#   record/    the run directory: CSV signals, events, summary.json, written so a kill leaves a record
#   report/    `rig report` / `rig compare`: the paper's figures from a run (matplotlib)
#   sweep/     `rig sweep`: a campaign of runs as tasks on Dask distributed
#   canopen_tools/  `rig sdo`, `rig nmt`, `rig scan`: the CANopen tools for people
#   experiments/  the shipped experiments (YAML)
# rig/ links everything else and nothing links rig/.
if(NOT (HANDRIG_WITH_CONTROLLERS AND HANDRIG_WITH_DRIVERS AND HANDRIG_WITH_PLANT_MODELS))
  message(STATUS "rig/ needs controllers, drivers and plant models: not built")
  return()
endif()
foreach(part support experiment loop resolve run emulate control virtual_bus record report sweep
    canopen_tools)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${part}/CMakeLists.txt)
    add_subdirectory(${part})
  endif()
endforeach()
add_subdirectory(cli)
