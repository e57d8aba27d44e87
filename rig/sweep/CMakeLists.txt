# rig/sweep: the Python behind `rig sweep` (run in place by the rig command, which has this
# directory's path compiled in): campaign.py reads and expands a campaign, sweep.py runs it on
# Dask distributed, sweep_task.py is the task a worker runs (`rig run` as a child).
#
# sweep_campaign_test: the campaign file's expansion against hand-written values, and every
# refusal before a task starts. sweep_dask_test: a real local cluster, a scheduler and two workers
# as processes on 127.0.0.1, a worker killed mid-campaign, Ctrl-C and --resume (about 20 s).
add_test(NAME sweep_campaign_test
         COMMAND ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/sweep_campaign_test.py
                 $<TARGET_FILE:rig> ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/rig/experiments)
add_test(NAME sweep_dask_test
         COMMAND ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/sweep_dask_test.py
                 $<TARGET_FILE:rig> ${CMAKE_CURRENT_SOURCE_DIR}/tests/small-campaign.yaml)
set_tests_properties(sweep_campaign_test sweep_dask_test PROPERTIES TIMEOUT 900)

# The shipped campaigns stay runnable as the experiment files change: every run of each is checked
# and resolved (rig sweep --check: no cluster, nothing written).
file(GLOB shipped_campaigns CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/rig/campaigns/*.yaml)
foreach(campaign ${shipped_campaigns})
  get_filename_component(name ${campaign} NAME_WE)
  add_test(NAME sweep_check_${name} COMMAND $<TARGET_FILE:rig> sweep ${campaign} --check)
  set_tests_properties(sweep_check_${name} PROPERTIES PASS_REGULAR_EXPRESSION "every one checked and resolved")
endforeach()

# sweep_bus_test: `mode: bus`, two short lifts each on a bus of its own (User-Mode Linux here),
# at once on two workers (label vcan: it boots kernels).
add_test(NAME sweep_bus_test
         COMMAND ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tests/sweep_bus_test.py
                 $<TARGET_FILE:rig> ${CMAKE_CURRENT_SOURCE_DIR}/tests/bus-campaign.yaml)
set_tests_properties(sweep_bus_test PROPERTIES LABELS vcan TIMEOUT 1500 RESOURCE_LOCK handrig_vcan_bus)
