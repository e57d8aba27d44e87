# The module as a Python user meets it, run by /usr/bin/python3 with the module's build folder on
# PYTHONPATH. Expected values come from independent sources: the numpy/cvxopt reference (its
# fixtures, and the script itself run live), the `gfo` command on the same inputs, and geometry.
set(gfo_data ${CMAKE_CURRENT_SOURCE_DIR}/../../gfo/tests/data)
set(python_env "PYTHONPATH=$<TARGET_FILE_DIR:handrig_gfo_python>")
if(HANDRIG_SANITIZE)
  # An AddressSanitizer-built module in an uninstrumented interpreter needs the runtime first in
  # the process, and libstdc++ with it (else ASan's __cxa_throw interceptor finds no real one and
  # aborts at the first C++ exception); Python's own allocations at exit are not leaks of ours.
  foreach(lib asan stdc++)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=lib${lib}.so
                    OUTPUT_VARIABLE path OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
    list(APPEND preload ${path})
  endforeach()
  list(JOIN preload ":" preload)
  list(APPEND python_env "LD_PRELOAD=${preload}" "ASAN_OPTIONS=detect_leaks=0")
endif()

function(handrig_add_python_test name script)
  add_test(NAME ${name} COMMAND ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script} ${ARGN})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "${python_env}")
endfunction()

# All six algorithms x both representations against the reference (live on the paper's problem;
# labelled like the other checks that run the cvxopt reference).
handrig_add_python_test(gfo_python_reference_test reference_test.py ${gfo_data}
                        ${CMAKE_CURRENT_SOURCE_DIR}/../../gfo/tests/reference/gfo_reference.py)
set_tests_properties(gfo_python_reference_test PROPERTIES LABELS reference)
# The same verdicts, reasons, certificates and forces as `gfo solve`, and the same fields refused.
handrig_add_python_test(gfo_python_cli_parity_test cli_parity_test.py $<TARGET_FILE:gfo>
                        ${CMAKE_CURRENT_SOURCE_DIR}/../../gfo_cli/tests/problems ${gfo_data}/repro)
handrig_add_python_test(gfo_python_warm_start_test warm_start_test.py ${gfo_data})
handrig_add_python_test(gfo_python_input_errors_test input_errors_test.py)
handrig_add_python_test(gfo_python_gil_test gil_test.py)
