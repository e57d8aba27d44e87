# Project-wide compile settings, applied through one interface target that every project target
# links PRIVATE, so that settings never leak into a consumer's build.
add_library(handrig_build_options INTERFACE)
add_library(handrig::build_options ALIAS handrig_build_options)
target_compile_options(handrig_build_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wconversion -Wsign-conversion -Wnull-dereference -Wdouble-promotion
  -Wformat=2 -Wimplicit-fallthrough)
if(HANDRIG_WERROR)
  target_compile_options(handrig_build_options INTERFACE -Werror)
endif()
# Eigen's alignment is part of the layout of every type that holds a fixed-size Eigen member
# (gfo's ContactBlock, SolveResult): -march=native with AVX raises it to 32 bytes, which a user
# compiled with the default x86-64 flags (16) would not share across the installed library's
# boundary. Pinning 16, the x86-64 default, keeps -march=native's instructions (unaligned 32-byte
# packets) without that hazard (docs/gfo.md, "Using the optimizer in another project", also for
# the heap, which the pin does not cover).
target_compile_definitions(handrig_build_options INTERFACE EIGEN_MAX_ALIGN_BYTES=16)
if(HANDRIG_NATIVE AND NOT HANDRIG_SANITIZE)
  # AVX-512 code paths of Eigen trip GCC 12 false -Wmaybe-uninitialized reports inside its own
  # intrinsics headers; AVX2 gains nearly all of the speed for our small fixed-size kernels.
  target_compile_options(handrig_build_options INTERFACE -march=native -mno-avx512f)
endif()
if(HANDRIG_SANITIZE)
  target_compile_options(handrig_build_options INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(handrig_build_options INTERFACE -fsanitize=address,undefined)
endif()

# handrig_add_gtest(NAME SOURCES... LIBS ...): one test executable per unit, discovered by ctest.
function(handrig_add_gtest name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest_main handrig::build_options)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()
