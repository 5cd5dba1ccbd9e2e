#include "io/npy.h"

#include <cstring>
#include <filesystem>
#include <fstream>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace orpose {

absl::StatusOr<NpyFrames> ReadNpyFrames(const std::string& path, int num_rows,
                                        const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  // "\x93NUMPY", major, minor, header length (2 bytes in 1.0, else 4; little-endian), then a
  // Python dict literal {'descr': '<f8', 'fortran_order': False, 'shape': (F, B, 3), }.
  char magic[8];
  if (!in.read(magic, 8) || std::memcmp(magic, "\x93NUMPY", 6) != 0) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": not a .npy file (no \\x93NUMPY magic)"));
  }
  const int length_bytes = magic[6] == 1 ? 2 : 4;
  unsigned char bytes[4] = {0, 0, 0, 0};
  if (!in.read(reinterpret_cast<char*>(bytes), length_bytes)) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": truncated header"));
  }
  uint32_t header_length = 0;
  for (int i = length_bytes - 1; i >= 0; --i) header_length = header_length * 256 + bytes[i];
  std::string header(header_length, '\0');
  if (header_length > (1u << 20) || !in.read(header.data(), header_length)) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": truncated header"));
  }
  const bool f8 = absl::StrContains(header, "'descr': '<f8'");
  if (!f8 && !absl::StrContains(header, "'descr': '<f4'")) {
    return absl::InvalidArgumentError(absl::StrCat(
        path, ": descr: expected little-endian float32 or float64 ('<f4', '<f8'), header ",
        header));
  }
  if (!absl::StrContains(header, "'fortran_order': False")) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": fortran_order: expected False"));
  }
  const size_t open = header.find("'shape': (");
  const size_t close = open == std::string::npos ? open : header.find(')', open);
  if (close == std::string::npos) return absl::InvalidArgumentError(absl::StrCat(path, ": shape: missing"));
  std::vector<int64_t> shape;
  for (absl::string_view part :
       absl::StrSplit(header.substr(open + 10, close - open - 10), ',', absl::SkipWhitespace())) {
    int64_t value = 0;
    if (!absl::SimpleAtoi(absl::StripAsciiWhitespace(part), &value)) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": shape: cannot read '", part, "'"));
    }
    shape.push_back(value);
  }
  if (shape.size() != 3 || shape[0] < 0 || shape[1] != num_rows || shape[2] != 3) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": shape: expected (F, ", num_rows,
                                                   ", 3)", what, ", found (",
                                                   absl::StrJoin(shape, ", "), ")"));
  }
  const size_t count = static_cast<size_t>(shape[0]) * num_rows * 3;
  const uintmax_t expected = 8 + length_bytes + header_length + count * (f8 ? 8 : 4);
  if (std::filesystem::file_size(path) != expected) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": expected ", expected,
                                                   " bytes for shape (", shape[0], ", ", num_rows,
                                                   ", 3), found ",
                                                   std::filesystem::file_size(path)));
  }
  std::vector<double> values(count);
  if (f8) {
    in.read(reinterpret_cast<char*>(values.data()), count * sizeof(double));
  } else {
    std::vector<float> floats(count);
    in.read(reinterpret_cast<char*>(floats.data()), count * sizeof(float));
    std::copy(floats.begin(), floats.end(), values.begin());
  }
  if (!in) return absl::InvalidArgumentError(absl::StrCat(path, ": truncated data"));
  return NpyFrames{shape[0], std::move(values)};
}

}  // namespace orpose
