# handrig_malloc_counter: the allocation counter of the "allocates nothing in the cycle" tests
# (malloc_counter.hpp). An OBJECT library, so that its malloc replaces glibc's in every test
# executable that links it; never linked into anything but tests, never under the sanitizers.
if(NOT HANDRIG_SANITIZE)
  add_library(handrig_malloc_counter OBJECT src/malloc_counter.cpp)
  add_library(handrig::malloc_counter ALIAS handrig_malloc_counter)
  target_include_directories(handrig_malloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(handrig_malloc_counter PRIVATE handrig::build_options)
endif()
