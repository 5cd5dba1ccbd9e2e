file(GLOB ORPOSE_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(orpose_sim STATIC ${ORPOSE_SIM_SOURCES})
add_library(orpose::sim ALIAS orpose_sim)
target_link_libraries(orpose_sim PUBLIC orpose::core)
