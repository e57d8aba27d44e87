# rig/report: the Python scripts behind `rig report` and `rig compare` (run in place by the rig
# command, which has this directory's path compiled in), and their tests.
add_subdirectory(tests)
