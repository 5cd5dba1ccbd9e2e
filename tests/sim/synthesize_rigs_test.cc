// `orpose synth` with a rig per source: the dataset holds each rig, each
// sequence its rig and its frame rate (the source's rate over its subsampling),
// and each sequence's heatmaps come from its own rig's cameras.

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "core/heatmap.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/config.h"
#include "io/dataset.h"
#include "sim/synthesize.h"
#include "tests/testing/files.h"
#include "yaml-cpp/yaml.h"

namespace orpose::sim {
namespace {

using ::testing::HasSubstr;
using orpose::testing::TempPath;

// configs/sim/builtin.yaml with two rigs (the Total Capture-like ring and
// four_opencv.yaml) and its source twice: "near" at 30 Hz every 2nd frame in rig
// "ring", "far" at 15 Hz every 2nd frame in rig "studio", 2 s of walking each.
YAML::Node TwoRigConfig() {
  YAML::Node config = YAML::LoadFile(ConfigDir() + "/sim/builtin.yaml");
  config.remove("rig");
  config["rigs"] = YAML::Load("[{name: ring, file: " + ConfigDir() +
                              "/rigs/totalcapture_ring.yaml},"
                              " {name: studio, file: " +
                              ConfigDir() + "/rigs/four_opencv.yaml}]");
  YAML::Node source = config["motion"]["sources"][0];
  source["walk_seconds"] = 2;
  source["reach_seconds"] = 0;
  source["crouch_seconds"] = 0;
  YAML::Node near = YAML::Clone(source), far = YAML::Clone(source);
  near["name"] = "near";
  near["rig"] = "ring";
  far["name"] = "far";
  far["rig"] = "studio";
  far["fps"] = 15;
  config["motion"]["sources"] = YAML::Load("[]");
  config["motion"]["sources"].push_back(near);
  config["motion"]["sources"].push_back(far);
  return config;
}

std::string WriteConfig(const YAML::Node& config, const std::string& name) {
  const std::string path = TempPath(name);
  std::ofstream(path) << YAML::Dump(config);
  return path;
}

// Mean distance (image pixels) between each joint's heatmap peak, mapped to the
// image, and the projection of its ground truth through `cameras`.
double PeakToProjectionPx(const Frame& frame,
                          const std::vector<Camera>& cameras) {
  double sum = 0.0;
  int count = 0;
  for (int v = 0; v < frame.heatmaps.views(); ++v) {
    for (int j = 0; j < frame.heatmaps.joints(); ++j) {
      const std::optional<Eigen::Vector2d> pixel =
          cameras[v].Project(frame.ground_truth->col(j));
      if (!pixel) continue;
      sum += (FindPeak(frame.heatmaps, v, j).pixel_in_image - *pixel).norm();
      ++count;
    }
  }
  return sum / count;
}

TEST(SynthesizeRigsTest, EachSourceIsFilmedByItsRigAtItsRate) {
  const std::string config = WriteConfig(TwoRigConfig(), "two.yaml");
  const std::string out = TempPath("two.h5");
  std::ostringstream report;
  const absl::Status status = Synthesize(config, {}, out, report);
  ASSERT_TRUE(status.ok()) << status;
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader =
      DatasetReader::Open(out);
  ASSERT_TRUE(reader.ok()) << reader.status();
  const DatasetHeader& header = (*reader)->header();
  ASSERT_EQ(header.rigs.size(), 2u);
  EXPECT_EQ(header.rigs[0].name, "ring");
  EXPECT_EQ(header.rigs[0].cameras[1].name,
            "cam3");  // the ring's default cameras
  EXPECT_EQ(header.rigs[1].name, "studio");
  EXPECT_EQ(header.rigs[1].cameras[0].name, "north");
  EXPECT_FALSE(header.fps.has_value());  // the sequences' rates differ
  ASSERT_EQ((*reader)->num_frames(), 30 + 15);
  absl::StatusOr<Frame> near = (*reader)->ReadFrame(5),
                        far = (*reader)->ReadFrame(35);
  ASSERT_TRUE(near.ok() && far.ok());
  EXPECT_EQ(near->info.sequence, "near");
  EXPECT_EQ(near->info.rig, 0);
  EXPECT_DOUBLE_EQ(near->info.frame_rate_hz, 30.0);  // the rate of the frame numbers
  EXPECT_EQ(far->info.sequence, "far");
  EXPECT_EQ(far->info.rig, 1);
  EXPECT_DOUBLE_EQ(far->info.frame_rate_hz, 15.0);
  EXPECT_EQ(far->info.frame_in_sequence, 10);  // subsample 2
  // The heatmaps follow the sequence's own rig, not the other one.
  for (const Frame* frame : {&*near, &*far}) {
    const double own =
        PeakToProjectionPx(*frame, header.CamerasOf(frame->info));
    const double other =
        PeakToProjectionPx(*frame, header.rigs[1 - frame->info.rig].cameras);
    EXPECT_LT(own, 15.0) << frame->info.sequence;
    EXPECT_GT(other, 100.0) << frame->info.sequence;
  }
  std::remove(config.c_str());
  std::remove(out.c_str());
}

TEST(SynthesizeRigsTest, OneRigIsNamedAfterItsFileAndItsRateIsTheFilesFps) {
  const std::string out = TempPath("one.h5");
  std::ostringstream report;
  ASSERT_TRUE(Synthesize(ConfigDir() + "/sim/builtin.yaml",
                         {"motion.subsample=10"}, out, report)
                  .ok());
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader =
      DatasetReader::Open(out);
  ASSERT_TRUE(reader.ok()) << reader.status();
  ASSERT_EQ((*reader)->header().rigs.size(), 1u);
  EXPECT_EQ((*reader)->header().rigs[0].name, "totalcapture_ring");
  ASSERT_TRUE((*reader)->header().fps.has_value());
  EXPECT_DOUBLE_EQ(*(*reader)->header().fps, 30.0);  // 30 fps kept every 10th frame
  std::remove(out.c_str());
}

TEST(SynthesizeRigsTest, RigErrorsNameTheKey) {
  std::ostringstream report;
  YAML::Node unknown = TwoRigConfig();
  unknown["motion"]["sources"][1]["rig"] = "attic";
  absl::Status status =
      Synthesize(WriteConfig(unknown, "unknown.yaml"), {}, "", report);
  EXPECT_THAT(
      status.message(),
      HasSubstr(
          "motion.sources[1].rig: unknown rig 'attic'; known: ring, studio"));

  YAML::Node unnamed = TwoRigConfig();
  unnamed["motion"]["sources"][0].remove("rig");
  status = Synthesize(WriteConfig(unnamed, "unnamed.yaml"), {}, "", report);
  EXPECT_THAT(status.message(), HasSubstr("motion.sources[0].rig"));

  YAML::Node both = TwoRigConfig();
  both["rig"] = YAML::Load("{file: x.yaml}");
  status = Synthesize(WriteConfig(both, "both.yaml"), {}, "", report);
  EXPECT_THAT(status.message(),
              HasSubstr("expected either 'rig' (one camera rig) or 'rigs'"));

  YAML::Node uneven = TwoRigConfig();
  uneven["rigs"][1]["cameras"] = YAML::Load("[north, south]");
  status = Synthesize(WriteConfig(uneven, "uneven.yaml"), {}, "", report);
  EXPECT_THAT(status.message(), HasSubstr("rigs[1].cameras: expected 4 cameras "
                                          "(as rig 'ring'; every rig has the "
                                          "same views), found 2"));
  for (const char* name :
       {"unknown.yaml", "unnamed.yaml", "both.yaml", "uneven.yaml"}) {
    std::remove(TempPath(name).c_str());
  }
}

}  // namespace
}  // namespace orpose::sim
