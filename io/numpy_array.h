// numpy arrays from .npy files and .npz archives (numpy's zip of .npy members, stored or
// deflated; read with libzip). Only what orpose imports: little-endian float32/float64 (or
// int32/int64), C order, read whole into doubles. Errors name the file (and the member).
#ifndef ORPOSE_IO_NUMPY_ARRAY_H_
#define ORPOSE_IO_NUMPY_ARRAY_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace orpose {

struct NumpyArray {
  std::vector<int64_t> shape;
  std::vector<double> values;  // row-major (C order)
};

// The largest array read: 2^28 values (2 GiB as doubles).
inline constexpr uint64_t kMaxNumpyValues = uint64_t{1} << 28;

// One .npy image (format 1.0, 2.0 or 3.0): "\x93NUMPY", version, header length, a dict
// literal {'descr': '<f8', 'fortran_order': False, 'shape': (...), }, then the data.
// `where` names the file (and member) in messages.
absl::StatusOr<NumpyArray> ParseNpy(absl::string_view bytes, const std::string& where);

// `path` ending in .npz: the member `member` (".npy" appended when missing), or the only
// member when `member` is empty; any other path: a .npy file (`member` ignored).
absl::StatusOr<NumpyArray> ReadNumpyArray(const std::string& path, const std::string& member);

// The names of an .npz archive's members (without ".npy").
absl::StatusOr<std::vector<std::string>> NpzMembers(const std::string& path);

}  // namespace orpose

#endif  // ORPOSE_IO_NUMPY_ARRAY_H_
