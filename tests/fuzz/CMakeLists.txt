# libFuzzer targets (scripts/fuzz.sh builds them with clang in build-fuzz/ and runs each).
foreach(name config dataset bvh table openpose toml opencv npy ground_truth sensors)
  add_executable(${name}_fuzzer ${name}_fuzzer.cc)
  target_link_libraries(${name}_fuzzer PRIVATE orpose::sim)
  target_link_options(${name}_fuzzer PRIVATE -fsanitize=fuzzer)
  set_target_properties(${name}_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz)
endforeach()
