// The simulator's crops (sim/detector.h CropOptions) and the outside-crop share that
// `orpose synth` prints and records, and `orpose run` reports.
#include <cstdio>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/config.h"
#include "io/dataset.h"
#include "io/skeleton_io.h"
#include "nlohmann/json.hpp"
#include "sim/detector.h"
#include "sim/synthesize.h"
#include "tests/testing/cli.h"
#include "tests/testing/files.h"
#include "tests/testing/scene.h"
#include "yaml-cpp/yaml.h"

namespace orpose::sim {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using orpose::testing::TempPath;

Eigen::Vector2d ToHeatmap(const Affine2d& affine, const Camera& camera,
                          const Eigen::Vector3d& point) {
  return affine.leftCols<2>() * *camera.Project(point) + affine.col(2);
}

class CropTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
    ASSERT_TRUE(skeleton.ok());
    skeleton_ = *skeleton;
    camera_ = orpose::testing::RingCameras(1)[0];
    pose_ = orpose::testing::StandingPose(skeleton_, Eigen::Vector3d(0, 0, 1000));
  }
  // The heatmap bounding box of the pose's joints in the crop.
  Eigen::AlignedBox2d JointBox(const Affine2d& affine, const Eigen::Matrix3Xd& pose) const {
    Eigen::AlignedBox2d box;
    for (int j = 0; j < pose.cols(); ++j) box.extend(ToHeatmap(affine, camera_, pose.col(j)));
    return box;
  }
  Skeleton skeleton_;
  Camera camera_;
  Eigen::Matrix3Xd pose_;
};

TEST_F(CropTest, JointsModeIsTheJointsBoxWithTheMarginOnEachSide) {
  CropOptions options;  // the default: joints, margin 0.15
  ASSERT_EQ(options.mode, CropOptions::Mode::kJoints);
  const Affine2d affine = CropAffine(camera_, pose_, options, nullptr);
  const Eigen::AlignedBox2d box = JointBox(affine, pose_);
  // The larger side spans 64 / (1 + 2 · 0.15) heatmap px, centred on the map.
  EXPECT_NEAR(box.sizes().maxCoeff(), 64.0 / 1.3, 1e-9);
  EXPECT_NEAR(box.center().x(), 31.5, 1e-9);
  EXPECT_NEAR(box.center().y(), 31.5, 1e-9);
  options.margin = 0.0;
  const Eigen::AlignedBox2d tight = JointBox(CropAffine(camera_, pose_, options, nullptr), pose_);
  EXPECT_NEAR(tight.sizes().maxCoeff(), 64.0, 1e-9);
  EXPECT_NEAR(tight.min().y(), -0.5, 1e-9);  // a standing pose is taller than wide
}

TEST_F(CropTest, JointsModeKeepsLimbsTheRootBoxCuts) {
  // Legs reaching 1300 mm below the root (a jump's stretched legs, a low camera's view):
  // the root box ends 900 mm below the root.
  Eigen::Matrix3Xd pose = pose_;
  for (const char* name : {"lank", "rank"}) pose(2, skeleton_.JointIndex(name)) = -300.0;
  CropOptions root_box;
  root_box.mode = CropOptions::Mode::kRootBox;
  const Affine2d cut = CropAffine(camera_, pose, root_box, nullptr);
  EXPECT_TRUE(OutsideHeatmap(ToHeatmap(cut, camera_, pose.col(skeleton_.JointIndex("lank"))),
                             64, 64));
  const Affine2d fitted = CropAffine(camera_, pose, CropOptions(), nullptr);
  for (int j = 0; j < pose.cols(); ++j) {
    EXPECT_FALSE(OutsideHeatmap(ToHeatmap(fitted, camera_, pose.col(j)), 64, 64))
        << skeleton_.joint_names[j];
  }
}

TEST_F(CropTest, FewerThanTwoJointsInFrontOfTheCameraGiveTheWholeImage) {
  Eigen::Matrix3Xd pose = pose_;
  // Behind the camera: beyond its centre, away from the point it looks at.
  const Eigen::Vector3d behind = 2.0 * camera_.center_in_world - Eigen::Vector3d(0, 0, 1000);
  pose.colwise() = behind;
  pose.col(3) = Eigen::Vector3d(0, 0, 1000);
  const Affine2d affine = CropAffine(camera_, pose, CropOptions(), nullptr);
  EXPECT_NEAR(affine(0, 0), 64.0 / 1920.0, 1e-12);
}

TEST_F(CropTest, RenderUsesTheCropsOfTheSameStreamWithJitter) {
  CropOptions options;
  options.jitter_shift = 0.1;
  options.jitter_scale = 0.1;
  const std::vector<Camera> cameras = orpose::testing::RingCameras(3);
  const DetectorModel model(skeleton_, DefaultDetectorOptions(), options);
  std::mt19937_64 a(17), b(17);
  const std::vector<Affine2d> crops = model.Crops(cameras, pose_, &a);
  const DetectorModel::Output output = model.Render(cameras, pose_, Eigen::Matrix3Xd(), &b);
  bool jittered = false;
  for (int v = 0; v < 3; ++v) {
    EXPECT_EQ(output.heatmaps.heatmap_from_image(v), crops[v]) << "view " << v;
    const Affine2d still = CropAffine(cameras[v], pose_, CropOptions(), nullptr);
    jittered = jittered || !crops[v].isApprox(still);
  }
  EXPECT_TRUE(jittered);
}

TEST(CropOptionsTest, ParsesTheModeAndMarginStrictly) {
  CropOptions options;
  absl::StatusOr<ConfigNode> node =
      ConfigNode::FromString("{mode: root_box, margin: 0.2, below_mm: 1200}", "crop.yaml");
  ASSERT_TRUE(node.ok());
  ASSERT_TRUE(ParseCropOptions(*node, &options).ok());
  EXPECT_EQ(options.mode, CropOptions::Mode::kRootBox);
  EXPECT_EQ(options.margin, 0.2);
  EXPECT_EQ(options.below_mm, 1200.0);
  const YAML::Node yaml = CropOptionsToYaml(options);
  EXPECT_EQ(yaml["mode"].as<std::string>(), "root_box");
  EXPECT_EQ(yaml["margin"].as<double>(), 0.2);
  for (const auto& [text, key] : std::vector<std::pair<std::string, std::string>>{
           {"{mode: box}", "mode"}, {"{margin: -0.1}", "margin"}, {"{margins: 0.1}", "margins"}}) {
    absl::StatusOr<ConfigNode> bad = ConfigNode::FromString(text, "crop.yaml");
    ASSERT_TRUE(bad.ok());
    CropOptions parsed;
    const absl::Status status = ParseCropOptions(*bad, &parsed);
    EXPECT_FALSE(status.ok()) << text;
    EXPECT_THAT(std::string(status.message()), HasSubstr("crop.yaml")) << text;
    EXPECT_THAT(std::string(status.message()), HasSubstr(key)) << text;
  }
}

// The report compares with the paper's row for what is simulated, and only then.
TEST(PckhReportTest, ComparesWithThePaperRowOfTheSimulatedDataset) {
  SynthesisSummary summary;
  summary.frames = 10;
  summary.sequences = 1;
  summary.skeleton_name = "totalcapture16";
  std::ostringstream tc;
  PrintPckhReport(summary, tc);
  EXPECT_THAT(tc.str(), HasSubstr("paper SimpleNet (Total Capture, Table 1)"));
  EXPECT_THAT(tc.str(), HasSubstr(" 87.6 "));  // the paper's hip @1/12
  EXPECT_THAT(tc.str(), HasSubstr("truth outside the heatmap"));
  summary.skeleton_name = "h36m17";
  std::ostringstream h36m;
  PrintPckhReport(summary, h36m);
  EXPECT_THAT(h36m.str(), HasSubstr("the paper has no PCKh row for it"));
  EXPECT_THAT(h36m.str(), Not(HasSubstr("Table 1)")));
  EXPECT_THAT(h36m.str(), Not(HasSubstr(" 87.6 ")));
  EXPECT_EQ(PaperPckhFor("h36m17"), nullptr);
  EXPECT_EQ(PaperPckhFor("totalcapture16"), &PaperSimpleNetPckh());
}

// A root box that ends 300 mm below the root cuts the legs: synth prints the share, records
// it in the header (from the crops alone, before rendering) and `orpose run` reports the same
// share in metrics.json.
TEST(OutsideCropShareTest, SynthRecordsWhatRunReports) {
  const std::string data = TempPath("cut.h5"), out = TempPath("run");
  auto simulation = Simulation::Load(ConfigDir() + "/sim/builtin.yaml",
                                     {"crop.below_mm=300", "motion.subsample=8"});
  ASSERT_TRUE(simulation.ok()) << simulation.status();
  absl::StatusOr<SynthesisSummary> summary = (*simulation)->Run(data);
  ASSERT_TRUE(summary.ok()) << summary.status();
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader = DatasetReader::Open(data);
  ASSERT_TRUE(reader.ok()) << reader.status();
  const YAML::Node recorded = YAML::Load((*reader)->header().generator_config);
  const double ankle = recorded["outside_crop_share_pct"]["Ankle"].as<double>();
  EXPECT_GT(ankle, 50.0);
  EXPECT_EQ(recorded["outside_crop_share_pct"]["Shoulder"].as<double>(), 0.0);
  for (std::size_t c = 0; c < kGroupColumns.size(); ++c) {
    EXPECT_EQ(recorded["outside_crop_share_pct"][std::string(kGroupColumns[c])].as<double>(),
              summary->outside_crop[c])
        << kGroupColumns[c];
  }
  const orpose::testing::CommandResult run = orpose::testing::RunCli(
      "run --config " + ConfigDir() + "/experiments/demo.yaml --data " + data + " --out " + out +
      " --set 'pipeline=[{type: triangulate}]'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("| outside crop |"));
  const nlohmann::json metrics =
      nlohmann::json::parse(orpose::testing::ReadFile(out + "/metrics.json"));
  EXPECT_NEAR(metrics.at("outside_crop_share").at("Ankle").get<double>(), ankle, 1e-3);
  EXPECT_NEAR(metrics.at("outside_crop_share").at("Mean (All)").get<double>(),
              summary->outside_crop[8], 1e-3);
  std::remove(data.c_str());
  std::filesystem::remove_all(out);
}

}  // namespace
}  // namespace orpose::sim
