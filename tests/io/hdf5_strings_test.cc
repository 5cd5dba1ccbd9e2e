// Variable-length strings whose global heap is corrupt are refused before libhdf5 reads them
// (libhdf5 1.10.8 loops forever in H5HG_read on a collection whose object list does not
// advance). The files are made here: a vlen string attribute, then its heap collection damaged.

#include <hdf5.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/dataset.h"
#include "io/hdf5_util.h"
#include "io/predictions.h"
#include "tests/testing/files.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;

// Writes a file whose root has the vlen string attribute format = `value`, applies `damage` to
// its bytes at the first global heap collection ("GCOL") and returns the path.
std::string WriteDamaged(const std::string& name, const std::string& value,
                         const std::function<void(std::vector<char>&, size_t)>& damage) {
  const std::string path = testing::TempPath(name + ".h5");
  {
    hdf5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                      H5Fclose);
    EXPECT_TRUE(file.valid());
    EXPECT_TRUE(hdf5::WriteStringAttribute(file.get(), "format", value, path, "format").ok());
  }
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  in.close();
  const std::string signature = "GCOL";
  const auto at = std::search(bytes.begin(), bytes.end(), signature.begin(), signature.end());
  EXPECT_NE(at, bytes.end()) << "no global heap in " << path;
  if (at != bytes.end()) damage(bytes, static_cast<size_t>(at - bytes.begin()));
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), bytes.size());
  return path;
}

// The first object's header starts 16 bytes into the collection (8-byte lengths).
constexpr size_t kFirstObject = 16;

void ExpectRefused(const std::string& path, const std::string& what) {
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader = DatasetReader::Open(path);
  ASSERT_FALSE(reader.ok());
  EXPECT_THAT(reader.status().message(), HasSubstr(path)) << reader.status();
  EXPECT_THAT(reader.status().message(), HasSubstr("attribute format"));
  EXPECT_THAT(reader.status().message(), HasSubstr(what));
  absl::StatusOr<Predictions> predictions = ReadPredictionsFile(path);
  ASSERT_FALSE(predictions.ok());
  EXPECT_THAT(predictions.status().message(), HasSubstr(what));
  std::filesystem::remove(path);
}

TEST(Hdf5StringsTest, IntactStringIsRead) {
  const std::string path = WriteDamaged("strings_intact", "orpose-nothing", [](auto&, size_t) {});
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader = DatasetReader::Open(path);
  ASSERT_FALSE(reader.ok());  // read, then refused for its value
  EXPECT_THAT(reader.status().message(), HasSubstr("found 'orpose-nothing'"));
  std::filesystem::remove(path);
}

TEST(Hdf5StringsTest, ObjectListThatDoesNotAdvanceIsRefused) {
  // Index 0 (free space) of size 0: libhdf5's loader never moves past it.
  const std::string path = WriteDamaged("strings_loop", "orpose-dataset", [](auto& b, size_t g) {
    std::memset(b.data() + g + kFirstObject, 0, 16);
  });
  ExpectRefused(path, "corrupt object at offset 16");
}

TEST(Hdf5StringsTest, ObjectLargerThanTheStringIsRefused) {
  // The string's object claims 16 bytes (the same padded size, so the list still walks):
  // libhdf5 would copy them into a 14-byte buffer.
  const std::string path = WriteDamaged("strings_long", "orpose-dataset", [](auto& b, size_t g) {
    b[g + kFirstObject + 8] = 16;
  });
  ExpectRefused(path, "has length 14 but its heap object holds 16 bytes");
}

TEST(Hdf5StringsTest, CollectionBeyondTheFileIsRefused) {
  const std::string path = WriteDamaged("strings_size", "orpose-dataset", [](auto& b, size_t g) {
    b[g + 13] = 1;  // size += 2^40
  });
  ExpectRefused(path, "beyond the end of the file");
}

TEST(Hdf5StringsTest, MissingSignatureIsRefused) {
  const std::string path = WriteDamaged("strings_magic", "orpose-dataset", [](auto& b, size_t g) {
    b[g] = 'X';
  });
  ExpectRefused(path, "no global heap collection at address");
}

TEST(Hdf5StringsTest, MissingObjectIsRefused) {
  const std::string path = WriteDamaged("strings_index", "orpose-dataset", [](auto& b, size_t g) {
    b[g + kFirstObject] = 7;  // the string's object renumbered
  });
  ExpectRefused(path, "has no object 1");
}

}  // namespace
}  // namespace orpose
