handrig_add_gtest(record_line_file_test SOURCES line_file_test.cpp LIBS handrig::rig_record)
handrig_add_gtest(record_run_directory_test SOURCES run_directory_test.cpp LIBS handrig::rig_record)
handrig_add_gtest(record_summary_test SOURCES summary_test.cpp LIBS handrig::rig_record)
handrig_add_gtest(record_csv_events_test SOURCES csv_events_test.cpp LIBS handrig::rig_record)
handrig_add_gtest(record_run_recorder_test SOURCES run_recorder_test.cpp LIBS handrig::rig_record)
handrig_add_gtest(record_truth_join_test SOURCES truth_join_test.cpp LIBS handrig::rig_record)
# Interposes malloc to count allocations, which AddressSanitizer's allocator forbids: plain build
# only (as gfo_allocation_test).
if(NOT HANDRIG_SANITIZE)
  handrig_add_gtest(record_allocation_test SOURCES allocation_test.cpp LIBS handrig::rig_record handrig::malloc_counter)
endif()

# kill_test starts kill_writer (a stand-in for the control loop) and SIGKILLs it.
add_executable(record_kill_writer kill_writer.cpp)
target_link_libraries(record_kill_writer PRIVATE handrig::rig_record handrig::build_options)
handrig_add_gtest(record_kill_test SOURCES kill_test.cpp LIBS handrig::rig_record)
target_compile_definitions(record_kill_test PRIVATE HANDRIG_KILL_WRITER="$<TARGET_FILE:record_kill_writer>")
add_dependencies(record_kill_test record_kill_writer)
