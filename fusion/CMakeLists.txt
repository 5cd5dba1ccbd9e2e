file(GLOB ORPOSE_FUSION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(orpose_fusion STATIC ${ORPOSE_FUSION_SOURCES})
add_library(orpose::fusion ALIAS orpose_fusion)
target_link_libraries(orpose_fusion PUBLIC orpose::core orpose::io)
