#ifndef ORPOSE_IO_NPY_H_
#define ORPOSE_IO_NPY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"

namespace orpose {

// A numpy .npy file (format 1.0–3.0) of little-endian float32 or float64 in C order and of
// shape [F, num_rows, 3]: its F · num_rows · 3 values (as double) and F. `what` follows the
// expected shape in the error message (e.g. " (frames, keypoints, (u, v, c))"). Errors name
// the file.
struct NpyFrames {
  int64_t frames = 0;
  std::vector<double> values;
};
absl::StatusOr<NpyFrames> ReadNpyFrames(const std::string& path, int num_rows,
                                        const std::string& what);

}  // namespace orpose

#endif  // ORPOSE_IO_NPY_H_
