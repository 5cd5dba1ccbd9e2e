// libFuzzer target: one OpenPose JSON frame file (BODY_25) read as a camera's folder.

#include "io/keypoint_import.h"
#include "tests/fuzz/importer_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = orpose::fuzz::WriteInput("openpose", "000000.json", data, size);
  (void)orpose::ReadOpenPoseFolder(std::filesystem::path(path).parent_path().string(), 25);
  return 0;
}
