// libFuzzer target: the HDF5 dataset reader on arbitrary bytes (written to a file in /dev/shm,
// as HDF5 reads files), then every frame of what opens (at most 8).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include "io/dataset.h"
#include "io/predictions.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = "/dev/shm/orpose_dataset_fuzzer_" + std::to_string(getpid());
  FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return 0;
  std::fwrite(data, 1, size, file);
  std::fclose(file);
  absl::StatusOr<std::unique_ptr<orpose::DatasetReader>> reader =
      orpose::DatasetReader::Open(path);
  if (reader.ok()) {
    (void)orpose::LoadDatasetSkeleton((*reader)->header(), path);
    for (int64_t f = 0; f < (*reader)->num_frames() && f < 8; ++f) {
      (void)(*reader)->ReadFrame(f);
    }
  }
  (void)orpose::ReadPredictionsFile(path);
  std::remove(path.c_str());
  return 0;
}
