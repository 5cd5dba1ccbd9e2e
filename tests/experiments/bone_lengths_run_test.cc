// `bone_lengths: estimate` in a run: a subject 10 % taller than the dataset's template gets
// its own lengths from the first pass, reported in solver_summary.json, and the frame solver
// using them is closer to the truth than with the template.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/skeleton.h"
#include "experiments/experiment.h"
#include "gtest/gtest.h"
#include "io/dataset.h"
#include "io/skeleton_io.h"
#include "nlohmann/json.hpp"
#include "tests/testing/files.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

namespace fs = std::filesystem;

class BoneLengthsRunTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::MakeTempDir("bone_lengths_run");
    absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
    ASSERT_TRUE(skeleton.ok()) << skeleton.status();
    DatasetHeader header = testing::SceneHeader(*skeleton, SingleRig(testing::RingCameras(4)));
    std::vector<Eigen::Matrix3Xd> poses;
    for (int f = 0; f < 24; ++f) {
      const Eigen::Matrix3Xd standard =
          testing::StandingPose(*skeleton, Eigen::Vector3d(15.0 * f, -10.0 * f, 950), 0.1 * f);
      const Eigen::Vector3d root = standard.col(0);
      poses.push_back(((standard.colwise() - root) * 1.1).colwise() + root);
      if (f == 0) header.bone_length_template_mm = BoneLengths(*skeleton, standard);
    }
    truth_ = BoneLengths(*skeleton, poses.front());
    joint_names_ = skeleton->joint_names;
    bones_ = skeleton->bones;
    absl::StatusOr<std::unique_ptr<DatasetWriter>> writer =
        DatasetWriter::Create((dir_ / "scene.h5").string(), header);
    ASSERT_TRUE(writer.ok()) << writer.status();
    for (int f = 0; f < 24; ++f) {
      Frame frame = testing::RenderFrame(*skeleton, header.rigs[0].cameras, poses[f]);
      frame.index = f;
      frame.info = {"walk", "tall", "walk", f};
      ASSERT_TRUE((*writer)->Append(frame).ok());
    }
    ASSERT_TRUE((*writer)->Close().ok());
    std::ofstream(dir_ / "run.yaml") << "dataset: " << (dir_ / "scene.h5").string()
                                     << "\npipeline:\n  - {type: triangulate}\n"
                                        "  - {type: ceres_refine, data_term: keypoint}\n";
  }
  void TearDown() override { fs::remove_all(dir_); }

  absl::StatusOr<ExperimentResult> Run(const std::string& lengths, const std::string& out) {
    ExperimentRequest request;
    request.config_path = (dir_ / "run.yaml").string();
    request.output_dir = (dir_ / out).string();
    request.overrides = {"bone_lengths=" + lengths};
    request.threads = 1;
    std::ostringstream progress;
    return RunExperiment(request, progress);
  }

  fs::path dir_;
  std::vector<double> truth_;
  std::vector<std::string> joint_names_;
  std::vector<Bone> bones_;
};

TEST_F(BoneLengthsRunTest, EstimatedLengthsAreReportedAndUsed) {
  absl::StatusOr<ExperimentResult> templated = Run("dataset", "template");
  absl::StatusOr<ExperimentResult> estimated = Run("estimate", "estimate");
  ASSERT_TRUE(templated.ok()) << templated.status();
  ASSERT_TRUE(estimated.ok()) << estimated.status();

  std::ifstream in(dir_ / "estimate" / "solver_summary.json");
  const nlohmann::json summary = nlohmann::json::parse(in);
  ASSERT_TRUE(summary.contains("estimated_bone_lengths")) << summary.dump();
  const nlohmann::json& tall = summary["estimated_bone_lengths"]["tall"];
  // The peaks are quarter-pixel maxima of 64-px maps of a 2 m crop (≈ 8 mm steps): each
  // length within 6 mm, on average within a quarter of the template's 10 %.
  double error = 0.0, template_error = 0.0;
  for (std::size_t b = 0; b < bones_.size(); ++b) {
    const std::string& name = joint_names_[bones_[b].child];
    const double length = tall["lengths_mm"][name].get<double>();
    EXPECT_NEAR(length, truth_[b], 6.0) << name;
    EXPECT_EQ(tall["confident_frames"][name].get<long>(), 24) << name;
    error += std::abs(length - truth_[b]);
    template_error += truth_[b] / 11.0;
  }
  EXPECT_LT(error, template_error / 4.0);
  std::ifstream template_in(dir_ / "template" / "solver_summary.json");
  EXPECT_FALSE(nlohmann::json::parse(template_in).contains("estimated_bone_lengths"));
  // The frame solver's limb terms pull toward the lengths given: the subject's own are better.
  const auto mean_error = [](const ExperimentResult& result) {
    return result.stages.back().mpjpe_mm.back();
  };
  EXPECT_LT(mean_error(*estimated), mean_error(*templated));
}

}  // namespace
}  // namespace orpose
