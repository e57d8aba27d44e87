# The `rig` command: one file per subcommand, each adding itself to the CLI11 app.
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
add_executable(rig
  main.cpp
  emulate_command.cpp
  control_command.cpp
  run_command.cpp
  report_command.cpp
  sweep_command.cpp
  canopen_command.cpp
  python_script.cpp)
target_link_libraries(rig PRIVATE CLI11::CLI11 handrig::rig_record yaml-cpp handrig::build_options)
# `rig report` / `rig compare` run the scripts of rig/report with Debian's Python (matplotlib),
# `rig sweep` rig/sweep's (Dask).
target_compile_definitions(rig PRIVATE
  HANDRIG_PYTHON="${HANDRIG_PYTHON}"
  HANDRIG_REPORT_SCRIPTS="${CMAKE_CURRENT_SOURCE_DIR}/../report"
  # `rig sweep` runs rig/sweep/sweep.py (Dask distributed).
  HANDRIG_SWEEP_SCRIPTS="${CMAKE_CURRENT_SOURCE_DIR}/../sweep"
  # `rig run` on the bus where no interface is named: the script that provides one.
  HANDRIG_BUS_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/../bus/with_can_bus.sh")
# `rig emulate` (rig/emulate/).
target_link_libraries(rig PRIVATE handrig::rig_emulate)
# `rig run` for manipulation experiments, on the bus or in process (rig/run/).
target_link_libraries(rig PRIVATE handrig::rig_run)
# `rig control` (rig/control/).
target_link_libraries(rig PRIVATE handrig::rig_control)
# `rig sdo`, `rig nmt`, `rig scan` (rig/canopen_tools).
target_link_libraries(rig PRIVATE handrig::rig_canopen_tools)
