# handrig_rig_support: what the rig's programs share: reading YAML so every error names its key
# (yaml_map.hpp; yaml_reader.hpp with the file and line), and stopping cleanly on SIGINT/SIGTERM
# (stop_signals.hpp).
find_package(yaml-cpp REQUIRED)
add_library(handrig_rig_support STATIC src/yaml_map.cpp src/yaml_reader.cpp src/stop_signals.cpp)
add_library(handrig::rig_support ALIAS handrig_rig_support)
target_include_directories(handrig_rig_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_rig_support PUBLIC yaml-cpp PRIVATE handrig::build_options)
