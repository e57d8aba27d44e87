# handrig::rig_record: the run directory (CSV signals, events, summary.json) written so that a
# kill at any moment leaves whole lines and a summary marked incomplete; the rings the 1 kHz
# loop pushes into (Boost.Lockfree, header only, Debian's libboost-dev).
find_package(Boost 1.74 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)

add_library(handrig_rig_record
  src/line_file.cpp
  src/csv.cpp
  src/events.cpp
  src/run_directory.cpp
  src/run_recorder.cpp
  src/manipulation_signals.cpp
  src/plant_truth.cpp
  src/table_reader.cpp
  src/summary.cpp)
add_library(handrig::rig_record ALIAS handrig_rig_record)
target_include_directories(handrig_rig_record PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_rig_record
  PUBLIC handrig::gfo nlohmann_json::nlohmann_json
  PRIVATE Boost::headers Threads::Threads handrig::build_options)

add_subdirectory(tests)
