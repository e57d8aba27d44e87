# handrig_gfo_python: the optimizer as the Python module `handrig_gfo` (pybind11, numpy in and out;
# docs/gfo.md "From Python"). It links the optimizer and nothing else of the rig: the optimizer knows
# no CAN. Required, not optional: without pybind11-dev and python3-dev (tools/install-deps.sh) the
# configure fails here rather than leaving the module out unnoticed.
set(Python3_EXECUTABLE ${HANDRIG_PYTHON})  # Debian's numpy is visible to /usr/bin/python3 only
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 CONFIG REQUIRED)

# handrig_gfo is a static library compiled as position-dependent (PIE) code, which a shared module
# cannot contain (the link fails: "relocation R_X86_64_PC32 ... recompile with -fPIC"). Until
# handrig_gfo itself is built with POSITION_INDEPENDENT_CODE, the module links a position-
# independent twin compiled from handrig_gfo's own sources, include directories and links (read
# from the target, not repeated here), with the same handrig::build_options. Hidden visibility, as
# pybind11 gives the module, keeps its symbols inside the module and its calls direct.
get_target_property(gfo_sources handrig_gfo SOURCES)
get_target_property(gfo_source_dir handrig_gfo SOURCE_DIR)
list(TRANSFORM gfo_sources PREPEND ${gfo_source_dir}/)
get_target_property(gfo_public_links handrig_gfo INTERFACE_LINK_LIBRARIES)
list(FILTER gfo_public_links EXCLUDE REGEX "^\\$<LINK_ONLY:")  # its PRIVATE links: build_options
add_library(handrig_gfo_pic STATIC ${gfo_sources})
target_include_directories(handrig_gfo_pic PUBLIC $<TARGET_PROPERTY:handrig_gfo,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(handrig_gfo_pic PUBLIC ${gfo_public_links} PRIVATE handrig::build_options)
set_target_properties(handrig_gfo_pic PROPERTIES POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden
                      VISIBILITY_INLINES_HIDDEN ON)

# NO_EXTRAS: no link-time optimization and no strip, which pybind11 would add in Release; nothing
# else in the project is built with LTO. handrig::build_options gives the module the library's
# flags (-march=native changes the alignment of the fixed-size Eigen types both sides share).
pybind11_add_module(handrig_gfo_python NO_EXTRAS src/gfo_python.cpp)
set_target_properties(handrig_gfo_python PROPERTIES OUTPUT_NAME handrig_gfo)
target_link_libraries(handrig_gfo_python PRIVATE handrig_gfo_pic handrig::build_options)

add_subdirectory(tests)
