// Values no recording has, as a flipped bit gives them (issue 14, class 12), are refused on
// read with the file, the field, the frame and the value.

#include <hdf5.h>

#include <filesystem>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/dataset.h"
#include "tests/testing/cli.h"
#include "tests/testing/files.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;

class DatasetBoundsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = testing::TempPath("dataset_bounds.h5");
    ASSERT_TRUE(testing::WriteSceneDataset(path_, 2).ok());
  }
  void TearDown() override { std::filesystem::remove(path_); }

  // Overwrites one double of `field` at element `index` (row-major).
  void Poke(const char* field, hsize_t index, double value) {
    const hid_t file = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const hid_t dataset = H5Dopen2(file, field, H5P_DEFAULT);
    const hid_t space = H5Dget_space(dataset);
    const int rank = H5Sget_simple_extent_ndims(space);
    hsize_t dims[8];
    H5Sget_simple_extent_dims(space, dims, nullptr);
    hsize_t coordinate[8];
    for (int r = rank - 1, rest = index; r >= 0; --r) {
      coordinate[r] = rest % dims[r];
      rest /= dims[r];
    }
    H5Sselect_elements(space, H5S_SELECT_SET, 1, coordinate);
    const hsize_t one = 1;
    const hid_t memory = H5Screate_simple(1, &one, nullptr);
    ASSERT_GE(H5Dwrite(dataset, H5T_NATIVE_DOUBLE, memory, space, H5P_DEFAULT, &value), 0);
    H5Sclose(memory);
    H5Sclose(space);
    H5Dclose(dataset);
    H5Fclose(file);
  }

  std::string path_;
};

TEST_F(DatasetBoundsTest, HugeGroundTruthIsRefused) {
  Poke("/frames/ground_truth_mm", 0, 3.5e19);  // frame 0, joint 0 (Hip), x
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader = DatasetReader::Open(path_);
  ASSERT_TRUE(reader.ok()) << reader.status();
  const absl::StatusOr<Frame> frame = (*reader)->ReadFrame(0);
  ASSERT_FALSE(frame.ok());
  EXPECT_THAT(frame.status().message(),
              HasSubstr(path_ + ": /frames/ground_truth_mm (frame 0): joint 0"));
  EXPECT_THAT(frame.status().message(), HasSubstr("3.5e+19"));
  EXPECT_TRUE((*reader)->ReadFrame(1).ok());
}

TEST_F(DatasetBoundsTest, HugeAffineIsRefused) {
  Poke("/frames/heatmap_from_image", 6 + 2, 1e300);  // frame 0, view 1, translation x
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader = DatasetReader::Open(path_);
  ASSERT_TRUE(reader.ok()) << reader.status();
  const absl::StatusOr<Frame> frame = (*reader)->ReadFrame(0);
  ASSERT_FALSE(frame.ok());
  EXPECT_THAT(frame.status().message(), HasSubstr("/frames/heatmap_from_image (frame 0): view 1"));
}

TEST_F(DatasetBoundsTest, CameraValuesThatCannotBeRightAreRefusedOnOpen) {
  Poke("/cameras/intrinsics", 4 * 2 + 2, 1e12);  // camera 2, cx
  const absl::StatusOr<std::unique_ptr<DatasetReader>> reader = DatasetReader::Open(path_);
  ASSERT_FALSE(reader.ok());
  EXPECT_THAT(reader.status().message(), HasSubstr(path_ + ": /cameras (camera 2)"));
  EXPECT_THAT(reader.status().message(), HasSubstr("principal point"));
}

}  // namespace
}  // namespace orpose
