handrig_add_gtest(gfo_problem_json_test SOURCES problem_json_test.cpp LIBS handrig_gfo_json)

# The command as a user meets it: exit codes, one-line messages on bad input.
add_test(NAME gfo_cli_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:gfo> ${CMAKE_CURRENT_SOURCE_DIR}/problems
                 ${CMAKE_CURRENT_SOURCE_DIR}/../../gfo/tests/data/repro)
# Every algorithm's JSON output against the independent numpy/cvxopt reference, run live.
add_test(NAME gfo_cli_vs_reference
         COMMAND ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_against_reference.py $<TARGET_FILE:gfo>
                 ${CMAKE_CURRENT_SOURCE_DIR}/../../gfo/tests/reference/gfo_reference.py ${CMAKE_CURRENT_SOURCE_DIR}/problems)
set_tests_properties(gfo_cli_vs_reference PROPERTIES LABELS reference)
