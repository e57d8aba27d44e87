# handrig_gfo_flow: the continuous version (48) of the optimizer's algorithms,
#   dP/dt = -beta grad_T Phi(P),
# integrated with SUNDIALS CVODE. A leaf target of its own so that handrig::gfo keeps Eigen as its
# only dependency: SUNDIALS is linked PRIVATE and appears in no public header.

add_library(handrig_gfo_flow
  src/continuous_flow.cpp
  src/tangent_projection.cpp)
add_library(handrig::gfo_flow ALIAS handrig_gfo_flow)
target_include_directories(handrig_gfo_flow PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_gfo_flow
  PUBLIC handrig::gfo
  PRIVATE handrig::sundials_handles
          handrig::build_options)
target_compile_features(handrig_gfo_flow PUBLIC cxx_std_20)

add_subdirectory(tests)
