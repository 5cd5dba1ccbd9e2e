// libFuzzer target: the numpy readers — .npy keypoints ([F, K, 3], K = 3), an .npz archive
// (libzip) and the heatmap array reader ([F, 1, 1, H, W]) — on the same bytes.

#include "io/keypoint_import.h"
#include "tests/fuzz/importer_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string npy = orpose::fuzz::WriteInput("npy", "keypoints.npy", data, size);
  (void)orpose::ReadKeypointsNpy(npy, 3);
  const std::string npz = orpose::fuzz::WriteInput("npy", "arrays.npz", data, size);
  (void)orpose::ReadKeypointsNpy(npz, 3);
  absl::StatusOr<orpose::ImportedHeatmaps> heatmaps = orpose::ReadHeatmapArray(npz, 1, 1);
  if (heatmaps.ok() && heatmaps->crops.empty()) {
    (void)orpose::ReadCropBoxes(npy, &*heatmaps);
  }
  return 0;
}
