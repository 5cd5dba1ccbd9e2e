#include "sim/synthesize.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/config.h"
#include "io/dataset.h"
#include "tests/testing/files.h"
#include "yaml-cpp/yaml.h"

namespace orpose::sim {
namespace {

using ::testing::HasSubstr;

std::string BuiltinConfig() { return ConfigDir() + "/sim/builtin.yaml"; }

using orpose::testing::TempPath;

TEST(SynthesizeTest, WritesADatasetWithHeaderAndFrames) {
  const std::string path = TempPath("builtin.h5");
  std::ostringstream report;
  const absl::Status status = Synthesize(BuiltinConfig(), {}, path, report);
  ASSERT_TRUE(status.ok()) << status;
  EXPECT_THAT(report.str(), HasSubstr("Mean (All)"));
  EXPECT_THAT(report.str(), HasSubstr("IMU mean angular error"));
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  const DatasetHeader& header = (*reader)->header();
  EXPECT_EQ(header.skeleton_name, "totalcapture16");
  EXPECT_EQ(header.rigs[0].cameras.size(), 4u);
  EXPECT_EQ(header.rigs[0].cameras[1].name, "cam3");
  EXPECT_EQ(header.heatmap_width, 64);
  EXPECT_TRUE(header.has_ground_truth);
  ASSERT_TRUE(header.bone_length_template_mm.has_value());
  EXPECT_EQ(header.bone_length_template_mm->size(), 15u);
  // The resolved config holds every model value, defaults included.
  const YAML::Node resolved = YAML::Load(header.generator_config);
  EXPECT_EQ(resolved["detector"]["groups"]["wrist"]["noise_visible_px"].as<double>(),
            DefaultDetectorOptions().groups[5].noise_visible_px);
  EXPECT_EQ(resolved["seed"].as<int>(), 7);
  EXPECT_TRUE(resolved["imu"]["heading_reversion_s"].IsDefined());
  EXPECT_EQ((*reader)->num_frames(), 120);
  absl::StatusOr<Frame> frame = (*reader)->ReadFrame(10);
  ASSERT_TRUE(frame.ok()) << frame.status();
  EXPECT_EQ(frame->info.sequence, "builtin_walk_reach_crouch");
  EXPECT_EQ(frame->info.frame_in_sequence, 20);  // subsample 2
  EXPECT_EQ(frame->heatmaps.views(), 4);
  EXPECT_EQ(frame->imu_directions.cols(), 8);
  ASSERT_TRUE(frame->ground_truth.has_value());
  std::remove(path.c_str());
}

TEST(SynthesizeTest, SameSeedSameBytesOtherSeedDiffers) {
  const std::string a = TempPath("a.h5"), b = TempPath("b.h5"), c = TempPath("c.h5");
  std::ostringstream report;
  const std::vector<std::string> few = {"motion.sources[0].walk_seconds=1",
                                        "motion.sources[0].reach_seconds=1",
                                        "motion.sources[0].crouch_seconds=1"};
  ASSERT_TRUE(Synthesize(BuiltinConfig(), few, a, report).ok());
  std::vector<std::string> one_thread = few;
  one_thread.push_back("threads=1");  // the thread count must not change the result
  ASSERT_TRUE(Synthesize(BuiltinConfig(), one_thread, b, report).ok());
  std::vector<std::string> other = few;
  other.push_back("seed=8");
  ASSERT_TRUE(Synthesize(BuiltinConfig(), other, c, report).ok());
  auto reader_a = DatasetReader::Open(a), reader_b = DatasetReader::Open(b),
       reader_c = DatasetReader::Open(c);
  ASSERT_TRUE(reader_a.ok() && reader_b.ok() && reader_c.ok());
  ASSERT_EQ((*reader_a)->num_frames(), (*reader_b)->num_frames());
  ASSERT_GT((*reader_a)->num_frames(), 10);
  bool any_difference = false;
  for (int64_t f = 0; f < (*reader_a)->num_frames(); ++f) {
    const absl::StatusOr<Frame> fa = (*reader_a)->ReadFrame(f), fb = (*reader_b)->ReadFrame(f),
                                fc = (*reader_c)->ReadFrame(f);
    ASSERT_TRUE(fa.ok() && fb.ok() && fc.ok());
    EXPECT_EQ(fa->heatmaps.values(), fb->heatmaps.values()) << "frame " << f;
    EXPECT_TRUE(fa->imu_directions.isApprox(fb->imu_directions, 0.0) ||
                fa->imu_directions == fb->imu_directions);
    any_difference = any_difference || fa->heatmaps.values() != fc->heatmaps.values();
  }
  EXPECT_TRUE(any_difference);
  for (const std::string& path : {a, b, c}) std::remove(path.c_str());
}

TEST(SynthesizeTest, ConfigErrorsNameTheKey) {
  std::ostringstream report;
  const absl::Status typo =
      Synthesize(BuiltinConfig(), {"detector.groups.wrist.noise_visble_px=1"}, "", report);
  ASSERT_FALSE(typo.ok());
  EXPECT_THAT(typo.message(), HasSubstr("noise_visble_px"));
  const absl::Status range =
      Synthesize(BuiltinConfig(), {"detector.groups.wrist.swap=1.5"}, "", report);
  EXPECT_THAT(range.message(), HasSubstr("swap"));
  const absl::Status joint =
      Synthesize(BuiltinConfig(), {"motion.joint_maps.builtin.rwri=RightPinky"}, "", report);
  EXPECT_THAT(joint.message(), HasSubstr("unknown source joint 'RightPinky'"));
  const absl::Status camera = Synthesize(BuiltinConfig(), {"rig.cameras=[cam9]"}, "", report);
  EXPECT_THAT(camera.message(), HasSubstr("unknown camera 'cam9'"));
}

TEST(SynthesizeTest, OtherConfigsLoad) {
  // The Human3.6M-like config (h36m17, the h36m-distortion rig) needs ../shared/data.
  const std::string probe = std::string(ORPOSE_SHARED_DATA_DIR) + "/mocap/cmu_131_01_walk.bvh";
  if (!std::ifstream(probe).good()) GTEST_SKIP() << "no " << probe << ": ../shared/data is absent";
  setenv("ORPOSE_SHARED_DATA_DIR", ORPOSE_SHARED_DATA_DIR, 1);
  for (const char* name : {"h36m_like.yaml", "totalcapture_like_ideal_imu.yaml"}) {
    auto simulation = Simulation::Load(ConfigDir() + "/sim/" + name, {"motion.subsample=40"});
    ASSERT_TRUE(simulation.ok()) << name << ": " << simulation.status();
    EXPECT_GT((*simulation)->num_frames(), 100) << name;
  }
}

TEST(SynthesizeTest, ConfigErrorsNameTheLine) {
  const std::string config = TempPath("typo.yaml");
  {
    std::ofstream out(config);
    out << "seed: 1\n"
           "skeleton: totalcapture16\n"
           "rig: {file: " << ConfigDir() << "/rigs/totalcapture_ring.yaml}\n"
           "motion:\n"
           "  sources: [{format: builtin, joint_map: m}]\n"
           "  joint_maps: {m: {}}\n"
           "detector:\n"
           "  groups:\n"
           "    knee: {noise_visble_px: 1}\n";
  }
  std::ostringstream report;
  const absl::Status status = Synthesize(config, {}, "", report);
  ASSERT_FALSE(status.ok());
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr(config + ":9:"));
  EXPECT_THAT(status.message(), HasSubstr("detector.groups.knee.noise_visble_px"));
  std::remove(config.c_str());
}

TEST(SynthesizeTest, MissingMotionFileIsNotFound) {
  const std::string config = TempPath("missing.yaml");
  {
    std::ifstream in(BuiltinConfig());
    std::stringstream text;
    text << in.rdbuf();
    std::string yaml = text.str();
    const size_t at = yaml.find("    - format: builtin");
    ASSERT_NE(at, std::string::npos);
    yaml.insert(at,
                "    - {format: table, path: /nonexistent/clip.tsv, fps: 120, joint_map: builtin}\n");
    std::ofstream out(config);
    // Rig paths are relative to the config file: point at the source tree's rig.
    size_t rig = yaml.find("../rigs/totalcapture_ring.yaml");
    yaml.replace(rig, 30, ConfigDir() + "/rigs/totalcapture_ring.yaml");
    out << yaml;
  }
  std::ostringstream report;
  const absl::Status status = Synthesize(config, {}, "", report);
  EXPECT_EQ(status.code(), absl::StatusCode::kNotFound) << status;
  EXPECT_THAT(status.message(), HasSubstr("/nonexistent/clip.tsv"));
  std::remove(config.c_str());
}

// The calibration: the defaults on the Total Capture-like benchmark (fewer frames here)
// stay within ±4 points of the paper's SimpleNet row in every cell.
TEST(CalibrationTest, PckhNearThePaperSimpleNetRow) {
  const std::string probe = std::string(ORPOSE_SHARED_DATA_DIR) + "/mocap/cmu_walking_train1.tsv";
  if (!std::ifstream(probe).good()) {
    GTEST_SKIP() << "no " << probe << ": ../shared/data is absent, calibration not checked";
  }
  setenv("ORPOSE_SHARED_DATA_DIR", ORPOSE_SHARED_DATA_DIR, 1);
  auto simulation = Simulation::Load(ConfigDir() + "/sim/totalcapture_like.yaml",
                                     {"motion.subsample=15"});
  ASSERT_TRUE(simulation.ok()) << simulation.status();
  EXPECT_GT((*simulation)->num_frames(), 500);
  const SynthesisSummary summary = (*simulation)->EvaluateDetector((*simulation)->detector_options());
  const auto& paper = PaperSimpleNetPckh();
  for (int t = 0; t < 3; ++t) {
    for (size_t c = 0; c < kGroupColumns.size(); ++c) {
      EXPECT_NEAR(summary.pckh[t][c], paper[t][c], 4.0)
          << "PCKh@" << kPckhThresholdNames[t] << " " << kGroupColumns[c];
    }
  }
}

}  // namespace
}  // namespace orpose::sim
