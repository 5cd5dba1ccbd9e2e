// Shared by the importer fuzz targets: the input written to a file under /dev/shm (the
// importers read files), named per process so that parallel runs do not collide.
#ifndef ORPOSE_TESTS_FUZZ_IMPORTER_FUZZ_H_
#define ORPOSE_TESTS_FUZZ_IMPORTER_FUZZ_H_

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

namespace orpose {
namespace fuzz {

// Writes `data` to /dev/shm/orpose_<target>_<pid>/<name> and returns that path.
inline std::string WriteInput(const char* target, const char* name, const uint8_t* data,
                              size_t size) {
  const std::string folder =
      std::string("/dev/shm/orpose_") + target + "_" + std::to_string(::getpid());
  std::filesystem::create_directories(folder);
  const std::string path = folder + "/" + name;
  FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return path;
  std::fwrite(data, 1, size, file);
  std::fclose(file);
  return path;
}

}  // namespace fuzz
}  // namespace orpose

#endif  // ORPOSE_TESTS_FUZZ_IMPORTER_FUZZ_H_
