// Several calibrations (/rigs) and per-sequence frame rates in a dataset file:
// round trips, the layout a one-rig file keeps (format_version 1, readable as
// before), the root `fps` as the fallback rate, and the errors of writer and
// reader.

#include <hdf5.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/dataset.h"
#include "tests/testing/files.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr int kViews = 3, kFrames = 6;

using testing::TempPath;

DatasetHeader Header(std::vector<CameraRig> rigs) {
  DatasetHeader header;
  header.skeleton_name = "test2";
  header.joint_names = {"root", "hip"};
  header.rigs = std::move(rigs);
  header.heatmap_height = header.heatmap_width = 8;
  return header;
}

// Rig "far" (7 m ring) is listed before rig "close" (4 m): not in name order.
std::vector<CameraRig> TwoRigs() {
  return {{"far", testing::RingCameras(kViews, 7000.0)},
          {"close", testing::RingCameras(kViews, 4000.0)}};
}

// Frame f of sequence "a" (frames 0-2) or "b" (3-5), with the given rig and
// rate.
Frame TestFrame(int f, int rig_a, int rig_b, double rate_a, double rate_b) {
  Frame frame;
  frame.index = f;
  const bool a = f < kFrames / 2;
  frame.info.sequence = a ? "a" : "b";
  frame.info.subject = a ? "S9" : "S11";
  frame.info.action = "walk";
  frame.info.frame_in_sequence = f;
  frame.info.rig = a ? rig_a : rig_b;
  frame.info.frame_rate_hz = a ? rate_a : rate_b;
  frame.heatmaps = HeatmapStack(kViews, 2, 8, 8);
  for (int v = 0; v < kViews; ++v)
    frame.heatmaps.set_heatmap_from_image(v, Affine2d::Identity());
  frame.imu_directions.resize(3, 0);
  return frame;
}

absl::Status WriteFile(const fs::path& path, const DatasetHeader& header,
                       int rig_a, int rig_b, double rate_a, double rate_b) {
  absl::StatusOr<std::unique_ptr<DatasetWriter>> writer =
      DatasetWriter::Create(path.string(), header);
  if (!writer.ok()) return writer.status();
  for (int f = 0; f < kFrames; ++f) {
    absl::Status status =
        (*writer)->Append(TestFrame(f, rig_a, rig_b, rate_a, rate_b));
    if (!status.ok()) return status;
  }
  return (*writer)->Close();
}

int64_t FormatVersion(const fs::path& path) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t attribute = H5Aopen(file, "format_version", H5P_DEFAULT);
  int64_t version = -1;
  H5Aread(attribute, H5T_NATIVE_INT64, &version);
  H5Aclose(attribute);
  H5Fclose(file);
  return version;
}

bool HasLink(const fs::path& path, const char* name) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const bool exists = H5Lexists(file, name, H5P_DEFAULT) > 0;
  H5Fclose(file);
  return exists;
}

void DeleteLink(const fs::path& path, const char* name) {
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(H5Ldelete(file, name, H5P_DEFAULT), 0);
  H5Fclose(file);
}

TEST(DatasetRigsTest, TwoRigsRoundTripInTheirOrderWithEachSequencesRigAndRate) {
  const fs::path path = TempPath("two.h5");
  ASSERT_TRUE(WriteFile(path, Header(TwoRigs()), 1, 0, 60.0, 25.0).ok());
  EXPECT_EQ(FormatVersion(path), kDatasetFormatVersionRigs);
  EXPECT_TRUE(HasLink(path, "/rigs"));
  EXPECT_FALSE(HasLink(path, "/cameras"));
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader =
      DatasetReader::Open(path.string());
  ASSERT_TRUE(reader.ok()) << reader.status();
  const DatasetHeader& header = (*reader)->header();
  ASSERT_EQ(header.rigs.size(), 2u);
  EXPECT_EQ(header.rigs[0].name, "far");
  EXPECT_EQ(header.rigs[1].name, "close");
  EXPECT_EQ(header.num_views(), kViews);
  for (int r = 0; r < 2; ++r) {
    for (int v = 0; v < kViews; ++v) {
      EXPECT_EQ(header.rigs[r].cameras[v].center_in_world,
                TwoRigs()[r].cameras[v].center_in_world);
      EXPECT_EQ(header.rigs[r].cameras[v].cam_from_world,
                TwoRigs()[r].cameras[v].cam_from_world);
    }
  }
  for (int f = 0; f < kFrames; ++f) {
    absl::StatusOr<Frame> frame = (*reader)->ReadFrame(f);
    ASSERT_TRUE(frame.ok()) << frame.status();
    EXPECT_EQ(frame->info.rig, f < 3 ? 1 : 0) << f;
    EXPECT_EQ(frame->info.frame_rate_hz, f < 3 ? 60.0 : 25.0) << f;
    EXPECT_EQ(header.CamerasOf(frame->info)[0].center_in_world.norm(),
              TwoRigs()[f < 3 ? 1 : 0].cameras[0].center_in_world.norm());
  }
}

TEST(DatasetRigsTest, OneRigKeepsVersionOneAndCamerasWithItsName) {
  const fs::path path = TempPath("one.h5");
  ASSERT_TRUE(WriteFile(path,
                        Header(SingleRig(testing::RingCameras(kViews), "S9")),
                        0, 0, 50.0, 0.0)
                  .ok());
  EXPECT_EQ(FormatVersion(path), kDatasetFormatVersion);
  EXPECT_TRUE(HasLink(path, "/cameras/names"));
  EXPECT_FALSE(HasLink(path, "/labels/sequence_rig"));
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader =
      DatasetReader::Open(path.string());
  ASSERT_TRUE(reader.ok()) << reader.status();
  ASSERT_EQ((*reader)->header().rigs.size(), 1u);
  EXPECT_EQ((*reader)->header().rigs[0].name, "S9");
  absl::StatusOr<Frame> a = (*reader)->ReadFrameMetadata(0),
                        b = (*reader)->ReadFrameMetadata(5);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->info.frame_rate_hz, 50.0);
  EXPECT_EQ(b->info.frame_rate_hz, 0.0);  // unknown: no root fps either
}

TEST(DatasetRigsTest, OldFilesReadAsOneDefaultRigWithTheRootFpsAsRate) {
  const fs::path path = TempPath("old.h5");
  DatasetHeader header = Header(SingleRig(testing::RingCameras(kViews)));
  header.fps = 30.0;
  ASSERT_TRUE(WriteFile(path, header, 0, 0, 0.0, 120.0).ok());
  DeleteLink(
      path,
      "/labels/sequence_frame_rate_hz");  // as written before rates were stored
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader =
      DatasetReader::Open(path.string());
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->header().rigs[0].name, "default");
  absl::StatusOr<Frame> b = (*reader)->ReadFrameMetadata(5);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(b->info.rig, 0);
  EXPECT_EQ(b->info.frame_rate_hz, 30.0);
}

TEST(DatasetRigsTest, ASequencesOwnRateWinsOverTheRootFps) {
  const fs::path path = TempPath("fps.h5");
  DatasetHeader header = Header(SingleRig(testing::RingCameras(kViews)));
  header.fps = 30.0;
  ASSERT_TRUE(WriteFile(path, header, 0, 0, 0.0, 120.0).ok());
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader =
      DatasetReader::Open(path.string());
  ASSERT_TRUE(reader.ok()) << reader.status();
  absl::StatusOr<Frame> a = (*reader)->ReadFrameMetadata(0),
                        b = (*reader)->ReadFrameMetadata(5);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->info.frame_rate_hz, 30.0);
  EXPECT_EQ(b->info.frame_rate_hz, 120.0);
}

TEST(DatasetRigsTest, WriterRefusesInconsistentRigsAndRates) {
  std::vector<CameraRig> uneven = TwoRigs();
  uneven[1].cameras.pop_back();
  absl::StatusOr<std::unique_ptr<DatasetWriter>> writer =
      DatasetWriter::Create(TempPath("uneven.h5"), Header(uneven));
  ASSERT_FALSE(writer.ok());
  EXPECT_THAT(writer.status().message(),
              HasSubstr("/rigs/close: expected 3 cameras (as /rigs/far; every "
                        "rig has the same "
                        "views), found 2"));

  std::vector<CameraRig> twins = TwoRigs();
  twins[1].name = "far";
  writer = DatasetWriter::Create(TempPath("twins.h5"), Header(twins));
  ASSERT_FALSE(writer.ok());
  EXPECT_THAT(writer.status().message(), HasSubstr("duplicate rig name 'far'"));

  twins[1].name = "a/b";
  writer = DatasetWriter::Create(TempPath("slash.h5"), Header(twins));
  ASSERT_FALSE(writer.ok());
  EXPECT_THAT(writer.status().message(), HasSubstr("without '/'"));

  writer =
      DatasetWriter::Create(TempPath("switch.h5"), Header(TwoRigs()));
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->Append(TestFrame(0, 0, 0, 60.0, 60.0)).ok());
  absl::Status status = (*writer)->Append(TestFrame(1, 1, 1, 60.0, 60.0));
  EXPECT_THAT(status.message(),
              HasSubstr("sequence 'a' began in rig 'far', this frame is in "
                        "'close'; a sequence has one rig"));
  status = (*writer)->Append(TestFrame(1, 0, 0, 50.0, 50.0));
  EXPECT_THAT(status.message(),
              HasSubstr("sequence 'a' began at 60 Hz, this frame says 50 Hz"));
  status = (*writer)->Append(TestFrame(1, 2, 2, 60.0, 60.0));
  EXPECT_THAT(status.message(),
              HasSubstr("rig index 2 outside the header's 2 rigs"));
  status = (*writer)->Append(TestFrame(1, 0, 0, -1.0, -1.0));
  EXPECT_THAT(status.message(), HasSubstr("expected a frame rate in [0, "));
}

TEST(DatasetRigsTest, ReaderNamesTheMissingOrUnknownRigOfASequence) {
  const fs::path path = TempPath("no_sequence_rig.h5");
  ASSERT_TRUE(WriteFile(path, Header(TwoRigs()), 1, 0, 60.0, 25.0).ok());
  DeleteLink(path, "/labels/sequence_rig");
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader =
      DatasetReader::Open(path.string());
  ASSERT_FALSE(reader.ok());
  EXPECT_THAT(reader.status().message(),
              HasSubstr("no_sequence_rig.h5: /labels/sequence_rig: missing "
                        "dataset: with 2 rigs "
                        "in /rigs each sequence names its rig"));

  const fs::path renamed = TempPath("renamed.h5");
  ASSERT_TRUE(WriteFile(renamed, Header(TwoRigs()), 1, 0, 60.0, 25.0).ok());
  const hid_t file = H5Fopen(renamed.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(H5Lmove(file, "/rigs/close", file, "/rigs/near", H5P_DEFAULT,
                    H5P_DEFAULT),
            0);
  H5Fclose(file);
  reader = DatasetReader::Open(renamed.string());
  ASSERT_FALSE(reader.ok());
  EXPECT_THAT(reader.status().message(),
              HasSubstr("/labels/sequence_rig: sequence 0 'a': unknown rig "
                        "'close'; the file's "
                        "rigs: far, near"));
}

TEST(DatasetRigsTest, ReaderRefusesAVersionThatDisagreesWithTheLayout) {
  const fs::path path = TempPath("version.h5");
  ASSERT_TRUE(WriteFile(path, Header(TwoRigs()), 1, 0, 60.0, 25.0).ok());
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  const hid_t attribute = H5Aopen(file, "format_version", H5P_DEFAULT);
  const int version = 1;
  H5Awrite(attribute, H5T_NATIVE_INT, &version);
  H5Aclose(attribute);
  H5Fclose(file);
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader =
      DatasetReader::Open(path.string());
  ASSERT_FALSE(reader.ok());
  EXPECT_THAT(
      reader.status().message(),
      HasSubstr("/rigs: a file with /rigs has format_version 2, found 1"));
}

// The documented layout as h5py (Debian's /usr/bin/python3) sees it.
TEST(DatasetRigsTest, H5pyReadsTheRigsAndTheSequenceTables) {
  constexpr char kPython[] = "/usr/bin/python3";
  if (access(kPython, X_OK) != 0 ||
      std::system(
          "/usr/bin/python3 -c 'import h5py, numpy' > /dev/null 2>&1") != 0) {
    GTEST_SKIP() << kPython
                 << " with h5py and numpy not found (Debian: python3-h5py)";
  }
  const fs::path path = TempPath("h5py.h5");
  ASSERT_TRUE(WriteFile(path, Header(TwoRigs()), 1, 0, 60.0, 25.0).ok());
  const fs::path script = TempPath("check.py");
  std::ofstream(script) << R"(import sys, h5py, numpy as np
with h5py.File(sys.argv[1], "r") as f:
    assert f.attrs["format_version"] == 2 and f.attrs["format_version"].dtype == np.int32
    assert "/cameras" not in f
    assert sorted(f["/rigs"].keys()) == ["close", "far"], list(f["/rigs"].keys())
    sequences = list(f["/labels/sequences"].asstr()[()])
    rigs = list(f["/labels/sequence_rig"].asstr()[()])
    assert sequences == ["a", "b"] and rigs == ["close", "far"], (sequences, rigs)
    rates = f["/labels/sequence_frame_rate_hz"]
    assert rates.dtype == np.float64 and list(rates[()]) == [60.0, 25.0]
    for name, radius in (("far", 7000.0), ("close", 4000.0)):
        T = f["/rigs/" + name + "/center_in_world_mm"][()]
        R = f["/rigs/" + name + "/cam_from_world"][()]
        assert T.shape == (3, 3) and R.shape == (3, 3, 3)
        assert np.allclose(np.hypot(T[:, 0], T[:, 1]), radius), T
        assert list(f["/rigs/" + name + "/names"].asstr()[()]) == ["cam1", "cam2", "cam3"]
    s = f["/frames/sequence_id"][0]
    assert rigs[s] == "close"
print("ok")
)";
  const std::string command = std::string(kPython) + " " + script.string() +
                              " " + path.string() + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[256];
  while (fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  EXPECT_EQ(pclose(pipe), 0) << output;
  EXPECT_EQ(output, "ok\n");
}

}  // namespace
}  // namespace orpose
