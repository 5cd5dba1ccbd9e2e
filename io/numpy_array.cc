#include "io/numpy_array.h"

#include <zip.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace orpose {
namespace {

absl::Status Bad(const std::string& where, absl::string_view message) {
  return absl::InvalidArgumentError(absl::StrCat(where, ": ", message));
}

// The value of `key` in the header dict: the text after "'key':" up to the next ',' at depth 0
// (or the closing ')' of a tuple).
absl::StatusOr<std::string> HeaderValue(const std::string& header, const std::string& key,
                                        const std::string& where) {
  const std::string quoted = absl::StrCat("'", key, "':");
  const size_t at = header.find(quoted);
  if (at == std::string::npos) return Bad(where, absl::StrCat("header: no '", key, "'"));
  const size_t start = at + quoted.size();
  size_t end = start;
  int depth = 0;
  for (; end < header.size(); ++end) {
    const char c = header[end];
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if ((c == ',' && depth == 0) || c == '}' || depth < 0) break;
  }
  if (depth > 0) return Bad(where, absl::StrCat("header: '", key, "' not closed"));
  return std::string(absl::StripAsciiWhitespace(header.substr(start, end - start)));
}

using ZipArchive = std::unique_ptr<zip_t, void (*)(zip_t*)>;

absl::StatusOr<ZipArchive> OpenZip(const std::string& path) {
  int error = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_RDONLY, &error);
  if (archive == nullptr) {
    zip_error_t details;
    zip_error_init_with_code(&details, error);
    const std::string message = zip_error_strerror(&details);
    zip_error_fini(&details);
    return Bad(path, absl::StrCat("cannot open the .npz (zip) archive: ", message));
  }
  return ZipArchive(archive, zip_discard);
}

}  // namespace

absl::StatusOr<NumpyArray> ParseNpy(absl::string_view bytes, const std::string& where) {
  if (bytes.size() < 10 || bytes.substr(0, 6) != absl::string_view("\x93NUMPY", 6)) {
    return Bad(where, "not a .npy file (no \\x93NUMPY magic)");
  }
  const unsigned char major = static_cast<unsigned char>(bytes[6]);
  if (major < 1 || major > 3) return Bad(where, absl::StrCat("unknown .npy version ", major));
  const size_t length_bytes = major == 1 ? 2 : 4;
  if (bytes.size() < 8 + length_bytes) return Bad(where, "truncated header");
  uint64_t header_length = 0;
  for (size_t i = length_bytes; i-- > 0;) {
    header_length = header_length * 256 + static_cast<unsigned char>(bytes[8 + i]);
  }
  const size_t data_start = 8 + length_bytes + header_length;
  if (header_length > (1u << 20) || data_start > bytes.size()) {
    return Bad(where, "truncated header");
  }
  const std::string header(bytes.substr(8 + length_bytes, header_length));
  absl::StatusOr<std::string> descr = HeaderValue(header, "descr", where);
  absl::StatusOr<std::string> order = HeaderValue(header, "fortran_order", where);
  absl::StatusOr<std::string> shape_text = HeaderValue(header, "shape", where);
  if (!descr.ok()) return descr.status();
  if (!order.ok()) return order.status();
  if (!shape_text.ok()) return shape_text.status();
  if (*order != "False") return Bad(where, "fortran_order: expected False (C order)");
  const std::string type = std::string(absl::StripSuffix(absl::StripPrefix(*descr, "'"), "'"));
  if (type != "<f4" && type != "<f8" && type != "<i4" && type != "<i8") {
    return Bad(where, absl::StrCat("descr: expected little-endian float32/float64/int32/int64 "
                                   "('<f4', '<f8', '<i4', '<i8'), found ", *descr));
  }
  const size_t item = type[2] == '4' ? 4 : 8;
  const absl::string_view inner = absl::StripSuffix(absl::StripPrefix(*shape_text, "("), ")");
  if (inner.size() + 2 != shape_text->size()) {
    return Bad(where, absl::StrCat("shape: expected a tuple, found ", *shape_text));
  }
  NumpyArray array;
  uint64_t count = 1;
  for (absl::string_view part : absl::StrSplit(inner, ',', absl::SkipWhitespace())) {
    int64_t value = 0;
    if (!absl::SimpleAtoi(absl::StripAsciiWhitespace(part), &value) || value < 0 ||
        value > static_cast<int64_t>(kMaxNumpyValues)) {
      return Bad(where, absl::StrCat("shape: cannot read '", part, "'"));
    }
    array.shape.push_back(value);
    count *= static_cast<uint64_t>(value);
    if (count > kMaxNumpyValues) {
      return Bad(where, absl::StrCat("shape ", *shape_text, ": more than ", kMaxNumpyValues,
                                     " values"));
    }
  }
  if (bytes.size() - data_start != count * item) {
    return Bad(where, absl::StrCat("expected ", count * item, " bytes for shape ",
                                   *shape_text, ", found ", bytes.size() - data_start));
  }
  array.values.resize(count);
  const char* data = bytes.data() + data_start;
  for (uint64_t i = 0; i < count; ++i) {
    const char* at = data + i * item;
    if (type == "<f8") {
      std::memcpy(&array.values[i], at, 8);
    } else if (type == "<f4") {
      float value;
      std::memcpy(&value, at, 4);
      array.values[i] = value;
    } else if (type == "<i4") {
      int32_t value;
      std::memcpy(&value, at, 4);
      array.values[i] = value;
    } else {
      int64_t value;
      std::memcpy(&value, at, 8);
      array.values[i] = static_cast<double>(value);
    }
  }
  return array;
}

absl::StatusOr<std::vector<std::string>> NpzMembers(const std::string& path) {
  absl::StatusOr<ZipArchive> archive = OpenZip(path);
  if (!archive.ok()) return archive.status();
  std::vector<std::string> names;
  const zip_int64_t count = zip_get_num_entries(archive->get(), 0);
  for (zip_int64_t i = 0; i < count; ++i) {
    const char* name = zip_get_name(archive->get(), i, 0);
    if (name != nullptr) names.emplace_back(absl::StripSuffix(name, ".npy"));
  }
  return names;
}

absl::StatusOr<NumpyArray> ReadNumpyArray(const std::string& path, const std::string& member) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  }
  // Data beyond the largest array plus a header cannot be an array we read.
  constexpr uint64_t kMaxBytes = kMaxNumpyValues * 8 + (1u << 20) + 16;
  std::string bytes;
  std::string where = path;
  if (!absl::EndsWithIgnoreCase(path, ".npz")) {
    const uint64_t size = std::filesystem::file_size(path, error);
    if (error || size > kMaxBytes) return Bad(path, "larger than any array orpose reads");
    bytes.resize(size);
    std::ifstream in(path, std::ios::binary);
    if (!in.read(bytes.data(), static_cast<std::streamsize>(size))) {
      return Bad(path, "cannot read");
    }
    return ParseNpy(bytes, where);
  }
  absl::StatusOr<ZipArchive> archive = OpenZip(path);
  if (!archive.ok()) return archive.status();
  zip_int64_t index = -1;
  if (member.empty()) {
    if (zip_get_num_entries(archive->get(), 0) != 1) {
      absl::StatusOr<std::vector<std::string>> names = NpzMembers(path);
      return Bad(path, absl::StrCat("expected one array, found ",
                                    names.ok() ? absl::StrJoin(*names, ", ") : "several"));
    }
    index = 0;
  } else {
    const std::string name = absl::EndsWith(member, ".npy") ? member : member + ".npy";
    index = zip_name_locate(archive->get(), name.c_str(), 0);
    if (index < 0) {
      absl::StatusOr<std::vector<std::string>> names = NpzMembers(path);
      return Bad(path, absl::StrCat("no array '", member, "' (found: ",
                                    names.ok() ? absl::StrJoin(*names, ", ") : "?", ")"));
    }
  }
  const char* name = zip_get_name(archive->get(), index, 0);
  where = absl::StrCat(path, " [", name == nullptr ? "?" : name, "]");
  zip_stat_t stat;
  zip_stat_init(&stat);
  if (zip_stat_index(archive->get(), index, 0, &stat) != 0 || !(stat.valid & ZIP_STAT_SIZE)) {
    return Bad(where, absl::StrCat("cannot read the member: ", zip_strerror(archive->get())));
  }
  if (stat.size > kMaxBytes) return Bad(where, "larger than any array orpose reads");
  std::unique_ptr<zip_file_t, int (*)(zip_file_t*)> file(
      zip_fopen_index(archive->get(), index, 0), zip_fclose);
  if (file == nullptr) {
    return Bad(where, absl::StrCat("cannot read the member: ", zip_strerror(archive->get())));
  }
  // Grown as the data arrives (1 MiB at a time), so that a stated size is never allocated
  // before the archive delivers it.
  constexpr uint64_t kChunk = uint64_t{1} << 20;
  uint64_t read = 0;
  while (read < stat.size) {
    bytes.resize(std::min<uint64_t>(stat.size, read + kChunk));
    const zip_int64_t got = zip_fread(file.get(), bytes.data() + read, bytes.size() - read);
    if (got <= 0) {
      return Bad(where, absl::StrCat("truncated or corrupt member (", read, " of ", stat.size,
                                     " bytes): ", zip_file_strerror(file.get())));
    }
    read += static_cast<uint64_t>(got);
  }
  return ParseNpy(bytes, where);
}

}  // namespace orpose
