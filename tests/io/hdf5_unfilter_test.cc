// hdf5::UnfilterChunk undoes what HDF5 itself wrote, for every filter order orpose reads raw
// (deflate, shuffle + deflate, with and without Fletcher32): equal to H5Dread bit for bit, and
// a damaged chunk is refused: by Fletcher32 where the file has it, by zlib's Adler-32 where not.

#include <hdf5.h>

#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "io/hdf5_util.h"
#include "tests/testing/files.h"

namespace orpose {
namespace {

constexpr hsize_t kRows = 3, kValues = 4096;

struct Filters {
  bool shuffle, fletcher32;
};

// A [kRows][kValues] float dataset, one chunk per row, written through HDF5's filters.
std::string WriteFiltered(const Filters& filters, std::vector<float>* values) {
  const std::string path = testing::TempPath("unfilter_" + std::to_string(filters.shuffle) +
                                              std::to_string(filters.fletcher32) + ".h5");
  std::mt19937 random(7);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  values->resize(kRows * kValues);
  // Smooth runs with noise, so that deflate has something to find.
  for (std::size_t i = 0; i < values->size(); ++i) {
    (*values)[i] = (i % 64 < 32) ? 0.0f : uniform(random);
  }
  hdf5::Handle file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  const hsize_t dims[2] = {kRows, kValues}, chunk[2] = {1, kValues};
  hdf5::Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
  hdf5::Handle properties(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  H5Pset_chunk(properties.get(), 2, chunk);
  if (filters.shuffle) H5Pset_shuffle(properties.get());
  H5Pset_deflate(properties.get(), 3);
  if (filters.fletcher32) H5Pset_fletcher32(properties.get());
  hdf5::Handle dataset(H5Dcreate2(file.get(), "x", H5T_IEEE_F32LE, space.get(), H5P_DEFAULT,
                                  properties.get(), H5P_DEFAULT),
                       H5Dclose);
  EXPECT_GE(H5Dwrite(dataset.get(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                     values->data()),
            0);
  return path;
}

class UnfilterChunkTest : public ::testing::TestWithParam<Filters> {};

TEST_P(UnfilterChunkTest, EqualsHdf5AndRefusesDamage) {
  std::vector<float> values;
  const std::string path = WriteFiltered(GetParam(), &values);
  hdf5::Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  hdf5::Handle dataset(H5Dopen2(file.get(), "x", H5P_DEFAULT), H5Dclose);
  ASSERT_TRUE(dataset.valid());
  const auto filters = hdf5::PlainFloatChunkFilters(dataset.get());
  ASSERT_TRUE(filters.has_value());
  ASSERT_EQ(filters->size(), 1u + GetParam().shuffle + GetParam().fletcher32);
  for (hsize_t row = 0; row < kRows; ++row) {
    absl::StatusOr<hdf5::RawChunk> chunk =
        hdf5::ReadRawChunk(dataset.get(), *filters, {row, 0}, path, "/x");
    ASSERT_TRUE(chunk.ok()) << chunk.status();
    std::vector<float> out(kValues, -1.0f);
    ASSERT_TRUE(hdf5::UnfilterChunk(*chunk, out.data(), out.size() * sizeof(float), path, "/x")
                    .ok());
    EXPECT_EQ(std::memcmp(out.data(), values.data() + row * kValues, kValues * sizeof(float)), 0)
        << "row " << row;

    // One bit in the middle of the deflated data: a checksum or inflate refuses it.
    hdf5::RawChunk flipped = *chunk;
    flipped.bytes[flipped.bytes.size() / 2] ^= 0x04;
    EXPECT_EQ(hdf5::UnfilterChunk(flipped, out.data(), out.size() * sizeof(float), path, "/x")
                  .code(),
              absl::StatusCode::kDataLoss);
    // The zlib trailer (Adler-32 of the inflated bytes): refused by Adler-32, or by Fletcher32
    // where that covers it.
    hdf5::RawChunk trailer = *chunk;
    const std::size_t adler_end = trailer.bytes.size() - (GetParam().fletcher32 ? 4 : 0);
    trailer.bytes[adler_end - 1] ^= 0x01;
    const absl::Status status =
        hdf5::UnfilterChunk(trailer, out.data(), out.size() * sizeof(float), path, "/x");
    EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss) << status;
    // A short output buffer is refused, never overrun.
    std::vector<float> small(kValues - 1);
    EXPECT_EQ(hdf5::UnfilterChunk(*chunk, small.data(), small.size() * sizeof(float), path, "/x")
                  .code(),
              absl::StatusCode::kDataLoss);
  }
  std::filesystem::remove(path);
}

INSTANTIATE_TEST_SUITE_P(FilterOrders, UnfilterChunkTest,
                         ::testing::Values(Filters{false, false}, Filters{true, false},
                                           Filters{false, true}, Filters{true, true}));

}  // namespace
}  // namespace orpose
