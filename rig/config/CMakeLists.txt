# handrig_rig_yaml: how the rig's YAML files are read, so every error names its key
# (yaml_map.hpp). Used by the readers of rig/emulate and rig/control.
find_package(yaml-cpp REQUIRED)
add_library(handrig_rig_yaml STATIC src/yaml_map.cpp)
add_library(handrig::rig_yaml ALIAS handrig_rig_yaml)
target_include_directories(handrig_rig_yaml PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_rig_yaml PUBLIC yaml-cpp PRIVATE handrig::build_options)
