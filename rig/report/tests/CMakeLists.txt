# A synthetic manipulation run written through the record library, for the report's lift and
# regrasp figures (the controller that will write real ones comes later).
add_executable(rig_synthetic_run synthetic_run.cpp)
target_link_libraries(rig_synthetic_run PRIVATE handrig::rig_record handrig::build_options)

# rig run / report / compare as a user meets them: paper-simulation against the optimizer's
# independent reference fixtures, the figures, report.md against summary.json, the refusals.
add_test(NAME rig_cli_test
         COMMAND ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/rig_cli_test.py
                 $<TARGET_FILE:rig> $<TARGET_FILE:rig_synthetic_run>
                 ${CMAKE_SOURCE_DIR}/rig/experiments
                 ${CMAKE_SOURCE_DIR}/controllers/gfo/tests/data/gfo_reference_cases.json)
set_tests_properties(rig_cli_test PROPERTIES TIMEOUT 600)
