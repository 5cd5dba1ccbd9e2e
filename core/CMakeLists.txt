file(GLOB ORPOSE_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(orpose_core STATIC ${ORPOSE_CORE_SOURCES})
add_library(orpose::core ALIAS orpose_core)
target_include_directories(orpose_core PUBLIC ${ORPOSE_ROOT})
target_link_libraries(orpose_core PUBLIC
  Eigen3::Eigen ${OpenCV_LIBS}
  absl::status absl::statusor absl::strings absl::str_format absl::span
  Threads::Threads)
