# handrig_gfo_python: the optimizer as the Python module `handrig_gfo` (pybind11, numpy in and out;
# docs/gfo.md "From Python"). It links the optimizer and nothing else of the rig: the optimizer knows
# no CAN. Required, not optional: without pybind11-dev and python3-dev (tools/install-deps.sh) the
# configure fails here rather than leaving the module out unnoticed.
set(Python3_EXECUTABLE ${HANDRIG_PYTHON})  # Debian's numpy is visible to /usr/bin/python3 only
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 CONFIG REQUIRED)

# NO_EXTRAS: no link-time optimization and no strip, which pybind11 would add in Release; nothing
# else in the project is built with LTO. handrig::build_options gives the module the library's
# flags. handrig_gfo is position-independent, so the shared module can contain it.
pybind11_add_module(handrig_gfo_python NO_EXTRAS src/gfo_python.cpp)
set_target_properties(handrig_gfo_python PROPERTIES OUTPUT_NAME handrig_gfo)
target_link_libraries(handrig_gfo_python PRIVATE handrig::gfo handrig::build_options)

add_subdirectory(tests)
