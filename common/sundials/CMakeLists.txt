# handrig_sundials_handles: unique_ptr handles for the SUNDIALS objects CVODE users create, so
# each user (the continuous flow, the joint servos) owns them the same way. Header only; its
# SUNDIALS link is INTERFACE, and users link this target PRIVATE so SUNDIALS stays out of their
# public headers.
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvode nvecserial sunmatrixdense sunlinsoldense)
add_library(handrig_sundials_handles INTERFACE)
add_library(handrig::sundials_handles ALIAS handrig_sundials_handles)
target_include_directories(handrig_sundials_handles INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(handrig_sundials_handles
  INTERFACE SUNDIALS::cvode SUNDIALS::nvecserial SUNDIALS::sunmatrixdense SUNDIALS::sunlinsoldense)
