file(GLOB ORPOSE_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
if(ORPOSE_SIM_SOURCES)
  add_library(orpose_sim STATIC ${ORPOSE_SIM_SOURCES})
  target_link_libraries(orpose_sim PUBLIC orpose::io)
else()
  add_library(orpose_sim INTERFACE)
  target_link_libraries(orpose_sim INTERFACE orpose::io)
endif()
add_library(orpose::sim ALIAS orpose_sim)
# Where "$SHARED_DATA/..." paths of simulation configs point when ORPOSE_SHARED_DATA_DIR is unset.
target_compile_definitions(orpose_sim PRIVATE
  ORPOSE_SHARED_DATA_DIR_DEFAULT="${ORPOSE_ROOT}/../shared/data")
