# Expected values come from independent sources: the numpy/cvxopt reference in reference/
# (fixtures in data/), hand derivations in the tests, and the paper's theorems.
set(GFO_TEST_DATA ${CMAKE_CURRENT_SOURCE_DIR}/data)
handrig_add_gtest(gfo_formulation_test SOURCES formulation_test.cpp LIBS handrig::gfo)
handrig_add_gtest(gfo_reference_test SOURCES reference_test.cpp LIBS handrig::gfo handrig_gfo_json)
target_compile_definitions(gfo_reference_test PRIVATE GFO_TEST_DATA="${GFO_TEST_DATA}")
handrig_add_gtest(gfo_convergence_test SOURCES convergence_test.cpp LIBS handrig::gfo handrig_gfo_json)
target_compile_definitions(gfo_convergence_test PRIVATE GFO_TEST_DATA="${GFO_TEST_DATA}")
handrig_add_gtest(gfo_warm_start_test SOURCES warm_start_test.cpp LIBS handrig::gfo)
# Interposes malloc to count allocations, which AddressSanitizer's own allocator forbids: this
# test runs in the plain build only (the sanitizer build checks memory errors instead).
if(NOT HANDRIG_SANITIZE)
  handrig_add_gtest(gfo_allocation_test SOURCES allocation_test.cpp LIBS handrig::gfo handrig::malloc_counter)
endif()
handrig_add_gtest(gfo_interior_point_test SOURCES interior_point_test.cpp LIBS handrig::gfo)

# The reference implementation's own self-test (hand-derived cases), so a broken reference
# cannot silently produce fixtures.
add_test(NAME gfo_reference_selftest
         COMMAND ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/reference/test_reference.py)
set_tests_properties(gfo_reference_selftest PROPERTIES LABELS reference)
handrig_add_gtest(gfo_certificate_test SOURCES certificate_test.cpp LIBS handrig::gfo handrig_gfo_json)
target_compile_definitions(gfo_certificate_test PRIVATE GFO_TEST_DATA="${GFO_TEST_DATA}")
# No false optimum: the inputs of ../shared/repro/gfo (copied to data/repro) and a seeded random
# sample, every answer checked from the forces alone.
handrig_add_gtest(gfo_robustness_test SOURCES robustness_test.cpp LIBS handrig::gfo handrig_gfo_json)
target_compile_definitions(gfo_robustness_test PRIVATE GFO_TEST_DATA="${GFO_TEST_DATA}")

# The installed package as another project uses it: find_package and pkg-config builds of the
# paper's grasp against the reference fixture (about 1 min: two compilations with Eigen). Not in
# the sanitizer build, whose library needs the sanitizers' runtime that a user's build lacks.
if(NOT HANDRIG_SANITIZE)
  add_test(NAME gfo_install_consumer_test
           COMMAND ${HANDRIG_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/install/install_consumer_test.py
                   ${CMAKE_COMMAND} ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer
                   ${GFO_TEST_DATA}/gfo_reference_cases.json)
  set_tests_properties(gfo_install_consumer_test PROPERTIES TIMEOUT 900)
endif()
