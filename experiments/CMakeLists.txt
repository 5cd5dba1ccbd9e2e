file(GLOB ORPOSE_EXPERIMENTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(orpose_experiments STATIC ${ORPOSE_EXPERIMENTS_SOURCES})
add_library(orpose::experiments ALIAS orpose_experiments)
target_link_libraries(orpose_experiments PUBLIC orpose::io orpose::fusion orpose::solvers)
