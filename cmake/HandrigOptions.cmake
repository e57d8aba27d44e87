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
