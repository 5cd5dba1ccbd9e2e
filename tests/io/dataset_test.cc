#include "io/dataset.h"

#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "Eigen/Geometry"
#include "core/skeleton.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/skeleton_io.h"
#include "tests/testing/files.h"

namespace orpose {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

constexpr int kViews = 3, kJoints = 4, kLimbs = 3, kHeight = 6, kWidth = 5, kFrames = 7;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using testing::TempPath;

// Three cameras: one per distortion model, each with its own pose and intrinsics.
std::vector<Camera> TestCameras() {
  std::vector<Camera> cameras;
  const Distortion models[kViews] = {Distortion::kOpenCv, Distortion::kH36m, Distortion::kNone};
  for (int v = 0; v < kViews; ++v) {
    Camera camera;
    camera.name = "cam" + std::to_string(v);
    camera.cam_from_world =
        Eigen::AngleAxisd(0.3 + v, Eigen::Vector3d(0.2, -1.0, 0.4 * v).normalized())
            .toRotationMatrix();
    camera.center_in_world = Eigen::Vector3d(1000.5 * v, -2000.25, 1500.0 + v);
    camera.fx = 1145.04 + v;
    camera.fy = 1143.78 - v;
    camera.cx = 512.54 + 0.5 * v;
    camera.cy = 515.45;
    camera.width = 1000 + v;
    camera.height = 1002;
    camera.distortion = models[v];
    camera.k1 = -0.207 + 0.01 * v;
    camera.k2 = 0.247;
    camera.k3 = -0.0031;
    camera.p1 = -0.00095;
    camera.p2 = -0.0014 * (v + 1);
    cameras.push_back(camera);
  }
  return cameras;
}

DatasetHeader TestHeader(bool with_ground_truth = true) {
  DatasetHeader header;
  header.skeleton_name = "test4";
  header.joint_names = {"root", "hip", "knee", "ankle"};
  header.imu_limb_names = {"root-hip", "hip-knee", "knee-ankle"};
  header.rigs = SingleRig(TestCameras());
  header.heatmap_height = kHeight;
  header.heatmap_width = kWidth;
  header.has_ground_truth = with_ground_truth;
  header.bone_length_template_mm = std::vector<double>{100.5, 420.25, 410.0};
  header.generator_config = "seed: 7\nrig: ring4\n";
  return header;
}

// A frame of random values; IMU limb (f + b) % 3 == 0 is missing.
Frame TestFrame(int f, bool with_ground_truth = true) {
  std::mt19937_64 random(1000 + f);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  Frame frame;
  frame.index = f;
  frame.info.sequence = f < 4 ? "s1_walking1" : "s2_acting3";
  frame.info.subject = f < 4 ? "s1" : "s2";
  frame.info.action = f < 4 ? "walking" : "acting";
  frame.info.frame_in_sequence = f < 4 ? 10 + f : f - 4;
  frame.heatmaps = HeatmapStack(kViews, kJoints, kHeight, kWidth);
  for (float& value : frame.heatmaps.values()) value = static_cast<float>(uniform(random));
  for (int v = 0; v < kViews; ++v) {
    Affine2d affine;
    affine << 0.05 + 0.01 * v, 0.001 * f, -20.0 + uniform(random), -0.002, 0.05,
        -15.0 + uniform(random);
    frame.heatmaps.set_heatmap_from_image(v, affine);
  }
  frame.imu_directions.resize(3, kLimbs);
  for (int b = 0; b < kLimbs; ++b) {
    if ((f + b) % 3 == 0) {
      frame.imu_directions.col(b).setConstant(kNaN);
    } else {
      frame.imu_directions.col(b) =
          Eigen::Vector3d(uniform(random), uniform(random), uniform(random)).normalized();
    }
  }
  if (with_ground_truth) {
    Eigen::Matrix3Xd joints(3, kJoints);
    for (int j = 0; j < kJoints; ++j) {
      joints.col(j) = 1000.0 * Eigen::Vector3d(uniform(random), uniform(random), uniform(random));
    }
    frame.ground_truth = joints;
  }
  return frame;
}

// Writes a valid file of kFrames frames.
void WriteTestFile(const std::string& path, bool with_ground_truth = true) {
  auto writer = DatasetWriter::Create(path, TestHeader(with_ground_truth));
  ASSERT_TRUE(writer.ok()) << writer.status();
  for (int f = 0; f < kFrames; ++f) {
    const absl::Status status = (*writer)->Append(TestFrame(f, with_ground_truth));
    ASSERT_TRUE(status.ok()) << status;
  }
  const absl::Status status = (*writer)->Close();
  ASSERT_TRUE(status.ok()) << status;
}

void ExpectSameImu(const ImuDirections& expected, const ImuDirections& actual) {
  ASSERT_EQ(expected.cols(), actual.cols());
  for (int b = 0; b < expected.cols(); ++b) {
    for (int r = 0; r < 3; ++r) {
      if (std::isnan(expected(r, b))) {
        EXPECT_TRUE(std::isnan(actual(r, b))) << "limb " << b;
      } else {
        EXPECT_EQ(expected(r, b), actual(r, b)) << "limb " << b;
      }
    }
  }
}

void ExpectSameFrame(const Frame& expected, const Frame& actual) {
  EXPECT_EQ(expected.index, actual.index);
  EXPECT_EQ(expected.info.sequence, actual.info.sequence);
  EXPECT_EQ(expected.info.subject, actual.info.subject);
  EXPECT_EQ(expected.info.action, actual.info.action);
  EXPECT_EQ(expected.info.frame_in_sequence, actual.info.frame_in_sequence);
  ASSERT_EQ(actual.heatmaps.views(), kViews);
  ASSERT_EQ(actual.heatmaps.joints(), kJoints);
  ASSERT_EQ(actual.heatmaps.height(), kHeight);
  ASSERT_EQ(actual.heatmaps.width(), kWidth);
  EXPECT_EQ(expected.heatmaps.values(), actual.heatmaps.values());
  for (int v = 0; v < kViews; ++v) {
    EXPECT_EQ(expected.heatmaps.heatmap_from_image(v), actual.heatmaps.heatmap_from_image(v));
  }
  ExpectSameImu(expected.imu_directions, actual.imu_directions);
  ASSERT_EQ(expected.ground_truth.has_value(), actual.ground_truth.has_value());
  if (expected.ground_truth.has_value()) {
    EXPECT_EQ(*expected.ground_truth, *actual.ground_truth);
  }
}

TEST(DatasetTest, RoundTripIsExact) {
  const std::string path = TempPath("round_trip.h5");
  WriteTestFile(path);
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->path(), path);
  EXPECT_EQ((*reader)->num_frames(), kFrames);
  const DatasetHeader expected = TestHeader();
  const DatasetHeader& header = (*reader)->header();
  EXPECT_EQ(header.skeleton_name, expected.skeleton_name);
  EXPECT_EQ(header.joint_names, expected.joint_names);
  EXPECT_EQ(header.imu_limb_names, expected.imu_limb_names);
  EXPECT_EQ(header.heatmap_height, kHeight);
  EXPECT_EQ(header.heatmap_width, kWidth);
  EXPECT_TRUE(header.has_ground_truth);
  EXPECT_EQ(header.bone_length_template_mm, expected.bone_length_template_mm);
  EXPECT_EQ(header.generator_config, expected.generator_config);
  ASSERT_EQ(header.rigs[0].cameras.size(), expected.rigs[0].cameras.size());
  for (int v = 0; v < kViews; ++v) {
    const Camera& a = expected.rigs[0].cameras[v];
    const Camera& b = header.rigs[0].cameras[v];
    EXPECT_EQ(a.name, b.name);
    EXPECT_EQ(a.cam_from_world, b.cam_from_world);
    EXPECT_EQ(a.center_in_world, b.center_in_world);
    EXPECT_EQ(a.fx, b.fx);
    EXPECT_EQ(a.fy, b.fy);
    EXPECT_EQ(a.cx, b.cx);
    EXPECT_EQ(a.cy, b.cy);
    EXPECT_EQ(a.width, b.width);
    EXPECT_EQ(a.height, b.height);
    EXPECT_EQ(a.distortion, b.distortion) << "camera " << v;
    EXPECT_EQ(a.k1, b.k1);
    EXPECT_EQ(a.k2, b.k2);
    EXPECT_EQ(a.k3, b.k3);
    EXPECT_EQ(a.p1, b.p1);
    EXPECT_EQ(a.p2, b.p2);
  }
  for (int f = 0; f < kFrames; ++f) {
    auto frame = (*reader)->ReadFrame(f);
    ASSERT_TRUE(frame.ok()) << frame.status();
    ExpectSameFrame(TestFrame(f), *frame);
  }
  // The round trip does not depend on the cameras' projections: check one anyway, so a
  // distortion model mixed up on reading shows.
  const Eigen::Vector3d point(100.0, 200.0, 5000.0);
  for (int v = 0; v < kViews; ++v) {
    const auto expected_pixel = expected.rigs[0].cameras[v].Project(point);
    const auto actual_pixel = header.rigs[0].cameras[v].Project(point);
    ASSERT_EQ(expected_pixel.has_value(), actual_pixel.has_value());
    if (expected_pixel.has_value()) {
      EXPECT_EQ(*expected_pixel, *actual_pixel);
    }
  }
}

TEST(DatasetTest, RoundTripWithoutGroundTruthOrTemplate) {
  const std::string path = TempPath("no_truth.h5");
  DatasetHeader header = TestHeader(false);
  header.bone_length_template_mm.reset();
  header.generator_config.clear();
  {
    auto writer = DatasetWriter::Create(path, header);
    ASSERT_TRUE(writer.ok()) << writer.status();
    for (int f = 0; f < 2; ++f) ASSERT_TRUE((*writer)->Append(TestFrame(f, false)).ok());
    ASSERT_TRUE((*writer)->Close().ok());
  }
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_FALSE((*reader)->header().has_ground_truth);
  EXPECT_FALSE((*reader)->header().bone_length_template_mm.has_value());
  EXPECT_EQ((*reader)->header().generator_config, "");
  auto frame = (*reader)->ReadFrame(1);
  ASSERT_TRUE(frame.ok()) << frame.status();
  ExpectSameFrame(TestFrame(1, false), *frame);
}

TEST(DatasetTest, EmptyDatasetAndNoImuLimbs) {
  const std::string path = TempPath("no_imu.h5");
  DatasetHeader header = TestHeader(false);
  header.imu_limb_names.clear();
  {
    auto writer = DatasetWriter::Create(path, header);
    ASSERT_TRUE(writer.ok()) << writer.status();
    ASSERT_TRUE((*writer)->Close().ok());
  }
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->num_frames(), 0);
  EXPECT_TRUE((*reader)->header().imu_limb_names.empty());
  EXPECT_EQ((*reader)->ReadFrame(0).status().code(), absl::StatusCode::kOutOfRange);

  const std::string path2 = TempPath("no_imu2.h5");
  {
    auto writer = DatasetWriter::Create(path2, header);
    ASSERT_TRUE(writer.ok()) << writer.status();
    Frame frame = TestFrame(0, false);
    frame.imu_directions.resize(3, 0);
    ASSERT_TRUE((*writer)->Append(frame).ok());
    ASSERT_TRUE((*writer)->Close().ok());
  }
  auto reader2 = DatasetReader::Open(path2);
  ASSERT_TRUE(reader2.ok()) << reader2.status();
  auto frame = (*reader2)->ReadFrame(0);
  ASSERT_TRUE(frame.ok()) << frame.status();
  EXPECT_EQ(frame->imu_directions.cols(), 0);
  EXPECT_EQ(frame->heatmaps.values(), TestFrame(0, false).heatmaps.values());
}

TEST(DatasetTest, ReadsAnyFrameFirstAndMetadataAlone) {
  const std::string path = TempPath("streaming.h5");
  WriteTestFile(path);
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  for (int f : {5, 2, 6, 0}) {
    auto frame = (*reader)->ReadFrame(f);
    ASSERT_TRUE(frame.ok()) << frame.status();
    ExpectSameFrame(TestFrame(f), *frame);
  }
  auto metadata = (*reader)->ReadFrameMetadata(3);
  ASSERT_TRUE(metadata.ok()) << metadata.status();
  EXPECT_TRUE(metadata->heatmaps.empty());
  EXPECT_EQ(metadata->info.sequence, TestFrame(3).info.sequence);
  ExpectSameImu(TestFrame(3).imu_directions, metadata->imu_directions);
  EXPECT_EQ(*metadata->ground_truth, *TestFrame(3).ground_truth);
  const absl::Status out_of_range = (*reader)->ReadFrame(kFrames).status();
  EXPECT_EQ(out_of_range.code(), absl::StatusCode::kOutOfRange);
  EXPECT_THAT(out_of_range.message(), HasSubstr(path));
}

// The heatmaps are stored one frame per chunk with deflate and the Fletcher32 checksum, which
// is what lets a reader decompress one frame without touching the others.
TEST(DatasetTest, HeatmapsAreChunkedPerFrameAndCompressed) {
  const std::string path = TempPath("layout.h5");
  WriteTestFile(path);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  const hid_t dataset = H5Dopen2(file, "/frames/heatmaps", H5P_DEFAULT);
  ASSERT_GE(dataset, 0);
  const hid_t properties = H5Dget_create_plist(dataset);
  ASSERT_EQ(H5Pget_layout(properties), H5D_CHUNKED);
  hsize_t chunk[5] = {0, 0, 0, 0, 0};
  ASSERT_EQ(H5Pget_chunk(properties, 5, chunk), 5);
  EXPECT_EQ(chunk[0], 1u);
  EXPECT_EQ(chunk[1], static_cast<hsize_t>(kViews));
  EXPECT_EQ(chunk[2], static_cast<hsize_t>(kJoints));
  EXPECT_EQ(chunk[3], static_cast<hsize_t>(kHeight));
  EXPECT_EQ(chunk[4], static_cast<hsize_t>(kWidth));
  std::vector<H5Z_filter_t> filters;
  for (int i = 0; i < H5Pget_nfilters(properties); ++i) {
    unsigned flags = 0;
    size_t count = 0;
    unsigned values[8];
    filters.push_back(H5Pget_filter2(properties, i, &flags, &count, values, 0, nullptr, nullptr));
  }
  EXPECT_THAT(filters, ::testing::ElementsAre(H5Z_FILTER_DEFLATE, H5Z_FILTER_FLETCHER32));
  H5Pclose(properties);
  H5Dclose(dataset);
  H5Fclose(file);
}

TEST(DatasetTest, TemporaryFileUntilClose) {
  const std::string path = TempPath("atomic.h5");
  const std::string temp = path + ".tmp-" + std::to_string(getpid());
  std::filesystem::remove(path);
  {
    auto writer = DatasetWriter::Create(path, TestHeader());
    ASSERT_TRUE(writer.ok()) << writer.status();
    ASSERT_TRUE((*writer)->Append(TestFrame(0)).ok());
    EXPECT_TRUE(std::filesystem::exists(temp));
    EXPECT_FALSE(std::filesystem::exists(path));
  }
  EXPECT_FALSE(std::filesystem::exists(temp)) << "the writer destroyed without Close() left its temp file";
  EXPECT_FALSE(std::filesystem::exists(path));
  {
    auto writer = DatasetWriter::Create(path, TestHeader());
    ASSERT_TRUE(writer.ok()) << writer.status();
    ASSERT_TRUE((*writer)->Append(TestFrame(0)).ok());
    ASSERT_TRUE((*writer)->Close().ok());
    EXPECT_FALSE(std::filesystem::exists(temp));
    EXPECT_TRUE(std::filesystem::exists(path));
    EXPECT_EQ((*writer)->Close().code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_EQ((*writer)->Append(TestFrame(1)).code(), absl::StatusCode::kFailedPrecondition);
  }
  EXPECT_TRUE(std::filesystem::exists(path));
}

TEST(DatasetTest, WriterRejectsBadFramesAndHeaders) {
  const std::string path = TempPath("bad_writes.h5");
  auto writer = DatasetWriter::Create(path, TestHeader());
  ASSERT_TRUE(writer.ok()) << writer.status();
  Frame nan_heatmap = TestFrame(0);
  nan_heatmap.heatmaps.at(1, 2, 3, 4) = std::numeric_limits<float>::quiet_NaN();
  absl::Status status = (*writer)->Append(nan_heatmap);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr(path), HasSubstr("/frames/heatmaps"), HasSubstr("view 1"),
                    HasSubstr("joint 2"), HasSubstr("x 4, y 3")));

  Frame wrong_views = TestFrame(0);
  wrong_views.heatmaps = HeatmapStack(kViews - 1, kJoints, kHeight, kWidth);
  status = (*writer)->Append(wrong_views);
  EXPECT_THAT(status.message(), AllOf(HasSubstr(path), HasSubstr("/frames/heatmaps")));

  Frame not_unit = TestFrame(1);
  not_unit.imu_directions.col(0) = Eigen::Vector3d(1.0, 1.0, 0.0);
  status = (*writer)->Append(not_unit);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr(path), HasSubstr("/frames/imu_directions"), HasSubstr("root-hip")));

  Frame resumed = TestFrame(0);
  resumed.info.sequence = "other";
  ASSERT_TRUE((*writer)->Append(TestFrame(0)).ok());
  ASSERT_TRUE((*writer)->Append(resumed).ok());
  EXPECT_THAT((*writer)->Append(TestFrame(0)).message(),
              AllOf(HasSubstr(path), HasSubstr("/frames/sequence_id"), HasSubstr("consecutive")));

  Frame no_truth = TestFrame(0, false);
  EXPECT_THAT((*writer)->Append(no_truth).message(), HasSubstr("/frames/ground_truth_mm"));
  // The writer is still usable after rejected frames.
  ASSERT_TRUE((*writer)->Append(resumed).ok());
  ASSERT_TRUE((*writer)->Close().ok());
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->num_frames(), 3);

  DatasetHeader bad_camera = TestHeader();
  bad_camera.rigs[0].cameras[1].fx = -3.0;
  EXPECT_THAT(DatasetWriter::Create(TempPath("x.h5"), bad_camera).status().message(),
              AllOf(HasSubstr("/cameras (camera 1)"), HasSubstr("fx")));
  DatasetHeader bad_template = TestHeader();
  bad_template.bone_length_template_mm->push_back(1.0);
  EXPECT_THAT(DatasetWriter::Create(TempPath("x.h5"), bad_template).status().message(),
              HasSubstr("/skeleton/bone_length_template_mm"));
  EXPECT_FALSE(DatasetWriter::Create("/nonexistent-dir/x.h5", TestHeader()).ok());
}

// ----- Malformed files.

TEST(DatasetTest, MissingFile) {
  const std::string path = TempPath("does_not_exist.h5");
  const absl::Status status = DatasetReader::Open(path).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(status.message(), HasSubstr(path));
}

TEST(DatasetTest, NotHdf5) {
  const std::string path = TempPath("text.h5");
  std::ofstream(path) << "frame,x,y,z\n0,1,2,3\n";
  const absl::Status status = DatasetReader::Open(path).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr(path), HasSubstr("not an HDF5 file")));
}

TEST(DatasetTest, TruncatedFile) {
  const std::string valid = TempPath("whole.h5");
  WriteTestFile(valid);
  const std::string path = TempPath("truncated.h5");
  const auto size = std::filesystem::file_size(valid);
  std::filesystem::copy_file(valid, path, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(path, size / 2);
  const absl::Status status = DatasetReader::Open(path).status();
  EXPECT_FALSE(status.ok());
  EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(status.message(), AllOf(HasSubstr(path), HasSubstr("truncated")));
}

// Opens a valid file with HDF5 directly and changes it.
class MalformedFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = TempPath(std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                     ".h5");
    WriteTestFile(path_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    file_ = H5Fopen(path_.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file_, 0);
  }
  void TearDown() override {
    if (file_ >= 0) H5Fclose(file_);
  }
  void CloseFile() {
    ASSERT_GE(H5Fclose(file_), 0);
    file_ = -1;
  }
  void Delete(const char* field) { ASSERT_GE(H5Ldelete(file_, field, H5P_DEFAULT), 0); }
  // Replaces `field` by a dataset of `dims` and `type` (values left at the fill value).
  void Replace(const char* field, std::vector<hsize_t> dims, hid_t type) {
    Delete(field);
    const hid_t space = H5Screate_simple(dims.size(), dims.data(), nullptr);
    const hid_t dataset =
        H5Dcreate2(file_, field, type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(dataset, 0);
    H5Dclose(dataset);
    H5Sclose(space);
  }
  // Writes `values` at `offset` (a single row of the last axis) into `field`.
  void WriteAt(const char* field, std::vector<hsize_t> offset, const std::vector<double>& values) {
    const hid_t dataset = H5Dopen2(file_, field, H5P_DEFAULT);
    ASSERT_GE(dataset, 0);
    const hid_t space = H5Dget_space(dataset);
    std::vector<hsize_t> count(offset.size(), 1);
    count.back() = values.size();
    H5Sselect_hyperslab(space, H5S_SELECT_SET, offset.data(), nullptr, count.data(), nullptr);
    const hsize_t n = values.size();
    const hid_t memory = H5Screate_simple(1, &n, nullptr);
    ASSERT_GE(H5Dwrite(dataset, H5T_NATIVE_DOUBLE, memory, space, H5P_DEFAULT, values.data()), 0);
    H5Sclose(memory);
    H5Sclose(space);
    H5Dclose(dataset);
  }
  absl::Status OpenStatus() {
    CloseFile();
    return DatasetReader::Open(path_).status();
  }
  absl::Status ReadFrameStatus(int frame) {
    CloseFile();
    auto reader = DatasetReader::Open(path_);
    if (!reader.ok()) return reader.status();
    return (*reader)->ReadFrame(frame).status();
  }

  std::string path_;
  hid_t file_ = -1;
};

TEST_F(MalformedFileTest, MissingDataset) {
  for (const char* field : {"/frames/imu_directions"}) Delete(field);
  const absl::Status status = OpenStatus();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr(path_), HasSubstr("/frames/imu_directions"),
                                      HasSubstr("missing dataset")));
}

TEST_F(MalformedFileTest, MissingGroup) {
  Delete("/cameras");
  const absl::Status status = OpenStatus();
  EXPECT_THAT(status.message(), AllOf(HasSubstr(path_), HasSubstr("/cameras/")));
}

TEST_F(MalformedFileTest, MissingFormatAttribute) {
  ASSERT_GE(H5Adelete(file_, "format_version"), 0);
  const absl::Status status = OpenStatus();
  EXPECT_THAT(status.message(), AllOf(HasSubstr(path_), HasSubstr("format_version")));
}

TEST_F(MalformedFileTest, WrongShape) {
  Replace("/frames/heatmaps", {kFrames, kViews, kJoints, kHeight}, H5T_IEEE_F32LE);
  const absl::Status status = OpenStatus();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr(path_), HasSubstr("/frames/heatmaps: expected shape [F,3,4,H,W]"),
                    HasSubstr("found [7,3,4,6]")));
}

TEST_F(MalformedFileTest, ImplausibleHeatmapSize) {
  // Only the dataspace is declared (no data written), so the file stays small.
  Delete("/frames/heatmaps");
  const hsize_t dims[5] = {kFrames, kViews, kJoints, 100000, 100000};
  const hsize_t chunk[5] = {1, 1, 1, 64, 64};
  const hid_t space = H5Screate_simple(5, dims, nullptr);
  const hid_t properties = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(properties, 5, chunk);
  const hid_t dataset = H5Dcreate2(file_, "/frames/heatmaps", H5T_IEEE_F32LE, space, H5P_DEFAULT,
                                   properties, H5P_DEFAULT);
  ASSERT_GE(dataset, 0);
  H5Dclose(dataset);
  H5Pclose(properties);
  H5Sclose(space);
  EXPECT_THAT(OpenStatus().message(),
              AllOf(HasSubstr(path_), HasSubstr("/frames/heatmaps"), HasSubstr("8192")));
}

TEST_F(MalformedFileTest, WrongShapeOfPerFrameData) {
  Replace("/frames/ground_truth_mm", {kFrames - 1, kJoints, 3}, H5T_IEEE_F64LE);
  const absl::Status status = OpenStatus();
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr(path_), HasSubstr("/frames/ground_truth_mm: expected shape [7,4,3]"),
                    HasSubstr("found [6,4,3]")));
}

TEST_F(MalformedFileTest, WrongDtype) {
  Replace("/frames/heatmaps", {kFrames, kViews, kJoints, kHeight, kWidth}, H5T_STD_I32LE);
  const absl::Status status = OpenStatus();
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr(path_), HasSubstr("/frames/heatmaps"),
                    HasSubstr("expected a floating-point dataset, found integer")));
}

TEST_F(MalformedFileTest, CameraCountMismatch) {
  Replace("/frames/heatmaps", {kFrames, kViews + 1, kJoints, kHeight, kWidth}, H5T_IEEE_F32LE);
  const absl::Status status = OpenStatus();
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr(path_), HasSubstr("/frames/heatmaps"),
                    HasSubstr("3 cameras in /cameras/names"), HasSubstr("found [7,4,4,6,5]")));
}

TEST_F(MalformedFileTest, CameraTablesDisagree) {
  Replace("/cameras/intrinsics", {kViews - 1, 4}, H5T_IEEE_F64LE);
  const absl::Status status = OpenStatus();
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr(path_), HasSubstr("/cameras/intrinsics: expected shape [3,4]"),
                    HasSubstr("found [2,4]")));
}

TEST_F(MalformedFileTest, UnknownDistortionModel) {
  Replace("/cameras/distortion_model", {kViews}, H5T_C_S1);
  const absl::Status status = OpenStatus();
  EXPECT_THAT(status.message(), AllOf(HasSubstr(path_), HasSubstr("/cameras/distortion_model")));
}

TEST_F(MalformedFileTest, NaNHeatmapFailsOnlyItsFrame) {
  WriteAt("/frames/heatmaps", {2, 1, 3, 4, 0}, {0.0, kNaN});
  const absl::Status status = ReadFrameStatus(2);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr(path_), HasSubstr("/frames/heatmaps (frame 2)"), HasSubstr("view 1"),
                    HasSubstr("joint 3"), HasSubstr("x 1, y 4"), HasSubstr("nan")));
  auto reader = DatasetReader::Open(path_);
  ASSERT_TRUE(reader.ok());
  EXPECT_TRUE((*reader)->ReadFrame(1).ok());
  EXPECT_TRUE((*reader)->ReadFrame(3).ok());
}

TEST_F(MalformedFileTest, InfHeatmap) {
  WriteAt("/frames/heatmaps", {4, 0, 0, 0, 0}, {std::numeric_limits<double>::infinity()});
  EXPECT_THAT(ReadFrameStatus(4).message(),
              AllOf(HasSubstr(path_), HasSubstr("/frames/heatmaps (frame 4)"), HasSubstr("inf")));
}

TEST_F(MalformedFileTest, NonUnitImuDirection) {
  WriteAt("/frames/imu_directions", {1, 0, 0}, {0.6, 0.6, 0.6});
  EXPECT_THAT(ReadFrameStatus(1).message(),
              AllOf(HasSubstr(path_), HasSubstr("/frames/imu_directions (frame 1)"),
                    HasSubstr("root-hip"), HasSubstr("unit vector")));
}

TEST_F(MalformedFileTest, PartlyMissingImuDirection) {
  WriteAt("/frames/imu_directions", {1, 1, 0}, {kNaN, 0.0, 1.0});
  EXPECT_THAT(ReadFrameStatus(1).message(),
              AllOf(HasSubstr("/frames/imu_directions (frame 1)"), HasSubstr("hip-knee")));
}

TEST_F(MalformedFileTest, NonFiniteGroundTruth) {
  WriteAt("/frames/ground_truth_mm", {5, 2, 0}, {kNaN});
  EXPECT_THAT(ReadFrameStatus(5).message(),
              AllOf(HasSubstr("/frames/ground_truth_mm (frame 5)"), HasSubstr("knee")));
}

TEST_F(MalformedFileTest, SingularCropAffine) {
  WriteAt("/frames/heatmap_from_image", {3, 2, 0, 0}, {0.0, 0.0, 1.0});
  WriteAt("/frames/heatmap_from_image", {3, 2, 1, 0}, {0.0, 0.0, 1.0});
  EXPECT_THAT(ReadFrameStatus(3).message(),
              AllOf(HasSubstr("/frames/heatmap_from_image (frame 3)"), HasSubstr("view 2")));
}

TEST_F(MalformedFileTest, LabelIndexOutOfRange) {
  const hid_t dataset = H5Dopen2(file_, "/frames/action_id", H5P_DEFAULT);
  ASSERT_GE(dataset, 0);
  std::vector<int32_t> ids(kFrames, 0);
  ids[6] = 9;
  ASSERT_GE(H5Dwrite(dataset, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, ids.data()), 0);
  H5Dclose(dataset);
  EXPECT_THAT(OpenStatus().message(),
              AllOf(HasSubstr(path_), HasSubstr("/frames/action_id"), HasSubstr("frame 6")));
}

TEST_F(MalformedFileTest, SequenceNotConsecutive) {
  const hid_t dataset = H5Dopen2(file_, "/frames/sequence_id", H5P_DEFAULT);
  ASSERT_GE(dataset, 0);
  const std::vector<int32_t> ids = {0, 0, 1, 1, 0, 1, 1};
  ASSERT_GE(H5Dwrite(dataset, H5T_NATIVE_INT32, H5S_ALL, H5S_ALL, H5P_DEFAULT, ids.data()), 0);
  H5Dclose(dataset);
  EXPECT_THAT(OpenStatus().message(), AllOf(HasSubstr(path_), HasSubstr("/frames/sequence_id"),
                                            HasSubstr("frame 4"), HasSubstr("consecutive")));
}

TEST_F(MalformedFileTest, GeneratorConfigIsOptional) {
  ASSERT_GE(H5Adelete(file_, "generator_config"), 0);
  CloseFile();
  auto reader = DatasetReader::Open(path_);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->header().generator_config, "");
}

TEST_F(MalformedFileTest, ReadsFixedLengthStrings) {
  // h5py and other writers may store fixed-length strings; the reader accepts them.
  Delete("/skeleton/joint_names");
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, 6);
  const hsize_t count = kJoints;
  const hid_t space = H5Screate_simple(1, &count, nullptr);
  const hid_t dataset = H5Dcreate2(file_, "/skeleton/joint_names", type, space, H5P_DEFAULT,
                                   H5P_DEFAULT, H5P_DEFAULT);
  const char names[kJoints][6] = {"root", "hip", "knee", "ankle"};
  ASSERT_GE(H5Dwrite(dataset, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, names), 0);
  H5Dclose(dataset);
  H5Sclose(space);
  H5Tclose(type);
  CloseFile();
  auto reader = DatasetReader::Open(path_);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->header().joint_names, TestHeader().joint_names);
}

TEST(DatasetTest, HeaderMatchesSkeletonPreset) {
  auto skeleton = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(skeleton.ok()) << skeleton.status();
  DatasetHeader header = TestHeader();
  header.skeleton_name = skeleton->name;
  header.joint_names = skeleton->joint_names;
  header.imu_limb_names.clear();
  for (int b = 0; b < skeleton->num_imu_limbs(); ++b) {
    header.imu_limb_names.push_back(ImuLimbName(*skeleton, b));
  }
  header.bone_length_template_mm = std::vector<double>(skeleton->num_bones(), 300.0);
  EXPECT_TRUE(CheckHeaderMatchesSkeleton(header, *skeleton, "d.h5").ok());
  EXPECT_EQ(header.imu_limb_names.front(), "rhip-rkne");

  DatasetHeader swapped = header;
  std::swap(swapped.joint_names[1], swapped.joint_names[2]);
  EXPECT_THAT(CheckHeaderMatchesSkeleton(swapped, *skeleton, "d.h5").message(),
              AllOf(HasSubstr("d.h5"), HasSubstr("/skeleton/joint_names")));
  DatasetHeader wrong_limbs = header;
  wrong_limbs.imu_limb_names.pop_back();
  EXPECT_THAT(CheckHeaderMatchesSkeleton(wrong_limbs, *skeleton, "d.h5").message(),
              HasSubstr("/skeleton/imu_limb_names"));
  DatasetHeader wrong_name = header;
  wrong_name.skeleton_name = "h36m17";
  EXPECT_THAT(CheckHeaderMatchesSkeleton(wrong_name, *skeleton, "d.h5").message(),
              HasSubstr("/skeleton (attribute name)"));
}

}  // namespace
}  // namespace orpose
