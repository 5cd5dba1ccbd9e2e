// What the dataset reader refuses beyond the shapes: heatmap chunks that defeat streaming
// frame by frame, and bytes the Fletcher32 checksum shows changed since writing.

#include <hdf5.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/skeleton.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/dataset.h"
#include "io/skeleton_io.h"
#include "tests/testing/files.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;
constexpr int kFrames = 6;

std::string WriteScene(const std::string& name) {
  const std::string path = testing::TempPath(name + ".h5");
  absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
  EXPECT_TRUE(skeleton.ok()) << skeleton.status();
  DatasetHeader header = testing::SceneHeader(*skeleton, SingleRig(testing::RingCameras(2)), 32);
  absl::StatusOr<std::unique_ptr<DatasetWriter>> writer = DatasetWriter::Create(path, header);
  EXPECT_TRUE(writer.ok()) << writer.status();
  for (int f = 0; f < kFrames; ++f) {
    Frame frame = testing::RenderFrame(
        *skeleton, header.rigs[0].cameras,
        testing::StandingPose(*skeleton, Eigen::Vector3d(10.0 * f, 0, 950), 0.1 * f), 32);
    frame.index = f;
    frame.info.sequence = "scene";
    frame.info.subject = "s1";
    frame.info.action = "stand";
    frame.info.frame_in_sequence = f;
    EXPECT_TRUE((*writer)->Append(frame).ok());
  }
  EXPECT_TRUE((*writer)->Close().ok());
  return path;
}

// Rewrites /frames/heatmaps as one chunk holding every frame, as a careless tool might.
void RechunkHeatmapsWhole(const std::string& path) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  hid_t dataset = H5Dopen2(file, "/frames/heatmaps", H5P_DEFAULT);
  hid_t space = H5Dget_space(dataset);
  hsize_t dims[5];
  ASSERT_EQ(H5Sget_simple_extent_dims(space, dims, nullptr), 5);
  std::vector<float> values(dims[0] * dims[1] * dims[2] * dims[3] * dims[4]);
  ASSERT_GE(H5Dread(dataset, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  H5Dclose(dataset);
  ASSERT_GE(H5Ldelete(file, "/frames/heatmaps", H5P_DEFAULT), 0);
  const hid_t properties = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(properties, 5, dims);
  H5Pset_deflate(properties, 1);
  dataset = H5Dcreate2(file, "/frames/heatmaps", H5T_IEEE_F32LE, space, H5P_DEFAULT, properties,
                       H5P_DEFAULT);
  ASSERT_GE(dataset, 0);
  ASSERT_GE(H5Dwrite(dataset, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  H5Pclose(properties);
  H5Sclose(space);
  H5Dclose(dataset);
  H5Fclose(file);
}

TEST(DatasetIntegrityTest, HeatmapChunksOfManyFramesAreRefusedNamingTheField) {
  const std::string path = WriteScene("whole_chunk");
  ASSERT_TRUE(DatasetReader::Open(path).ok());
  RechunkHeatmapsWhole(path);
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader = DatasetReader::Open(path);
  ASSERT_FALSE(reader.ok());
  EXPECT_EQ(reader.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(reader.status().message(), HasSubstr(path));
  EXPECT_THAT(reader.status().message(), HasSubstr("/frames/heatmaps"));
  EXPECT_THAT(reader.status().message(), HasSubstr("chunks of 6 frames"));
  std::filesystem::remove(path);
}

// One bit of the uncompressed ground truth flipped on disk: the checksum makes it a read
// error instead of a wrong value.
TEST(DatasetIntegrityTest, AFlippedBitInTheGroundTruthIsAReadError) {
  const std::string path = WriteScene("bit_flip");
  haddr_t address = 0;
  {
    const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t dataset = H5Dopen2(file, "/frames/ground_truth_mm", H5P_DEFAULT);
    const hid_t space = H5Dget_space(dataset);
    hsize_t offset[3];
    unsigned filter_mask = 0;
    hsize_t size = 0;
    ASSERT_GE(H5Dget_chunk_info(dataset, space, 0, offset, &filter_mask, &address, &size), 0);
    ASSERT_GT(size, 16u);
    H5Sclose(space);
    H5Dclose(dataset);
    H5Fclose(file);
  }
  {
    std::fstream file(path, std::ios::in | std::ios::out | std::ios::binary);
    file.seekg(static_cast<std::streamoff>(address + 7));  // the top byte of the first value
    char byte = 0;
    file.read(&byte, 1);
    byte ^= 0x10;
    file.seekp(static_cast<std::streamoff>(address + 7));
    file.write(&byte, 1);
  }
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader = DatasetReader::Open(path);
  absl::Status status = reader.status();
  if (reader.ok()) status = (*reader)->ReadFrame(0).status();
  EXPECT_FALSE(status.ok());
  EXPECT_THAT(status.message(), HasSubstr(path));
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace orpose
