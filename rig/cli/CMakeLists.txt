# The `rig` command: one file per subcommand, each adding itself to the CLI11 app.
find_package(CLI11 REQUIRED)
add_executable(rig
  main.cpp
  emulate_command.cpp
  run_command.cpp
  report_command.cpp)
target_link_libraries(rig PRIVATE CLI11::CLI11 handrig::build_options)
# `rig emulate` (rig/emulate/).
target_link_libraries(rig PRIVATE handrig::rig_emulate)
