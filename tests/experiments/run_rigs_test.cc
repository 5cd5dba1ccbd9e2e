// Cameras and frame rates per sequence through `orpose run`: a dataset of two
// subjects, each filmed by its own rig, is solved with each frame's own cameras
// (metrics over both in one run); labelling the sequences with the other rig
// spoils the answer; a sequence stage needs every clip's frame rate (the
// dataset's, or `frame_rate_hz` in the config).

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/skeleton.h"
#include "experiments/experiment.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/dataset.h"
#include "io/predictions.h"
#include "io/skeleton_io.h"
#include "tests/testing/files.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

constexpr int kFramesPerSequence = 6;

using testing::WriteFile;

struct Clip {
  std::string sequence, subject;
  int rendered_in;  // the rig whose cameras made the heatmaps
  int labelled;     // the rig the file names for the sequence
  double frame_rate_hz;
};

class RunRigsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::MakeTempDir("run_rigs"));
    // Two calibrations of four cameras: a ring of 5.4 m and one of 4 m.
    rigs_ =
        new std::vector<CameraRig>{{"S9", testing::RingCameras(4, 5400.0)},
                                   {"S11", testing::RingCameras(4, 4000.0)}};
    WriteDataset("two_rigs.h5", {{"S9_walk", "S9", 0, 0, 60.0},
                                 {"S11_walk", "S11", 1, 1, 25.0}});
    WriteDataset("swapped.h5", {{"S9_walk", "S9", 0, 1, 60.0},
                                {"S11_walk", "S11", 1, 0, 25.0}});
    WriteDataset("no_rate.h5", {{"S9_walk", "S9", 0, 0, 0.0},
                                {"S11_walk", "S11", 1, 1, 0.0}});
    for (const char* name : {"two_rigs", "swapped", "no_rate"}) {
      WriteFile(*dir_ / (std::string(name) + ".yaml"),
                "dataset: " + (*dir_ / (std::string(name) + ".h5")).string() +
                    "\nbone_lengths: dataset\nfusion: {type: none}\n"
                    "pipeline:\n  - {type: triangulate}\n");
      WriteFile(*dir_ / (std::string(name) + "_sequence.yaml"),
                "dataset: " + (*dir_ / (std::string(name) + ".h5")).string() +
                    "\nbone_lengths: dataset\nfusion: {type: none}\n"
                    "pipeline:\n  - {type: triangulate}\n  - {type: "
                    "sequence_refine}\n");
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete rigs_;
  }

  static void WriteDataset(const std::string& name,
                           const std::vector<Clip>& clips) {
    absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
    ASSERT_TRUE(skeleton.ok()) << skeleton.status();
    DatasetHeader header = testing::SceneHeader(*skeleton, *rigs_);
    std::vector<Eigen::Matrix3Xd> poses;
    for (int f = 0; f < kFramesPerSequence; ++f) {
      poses.push_back(testing::StandingPose(
          *skeleton, Eigen::Vector3d(30.0 * f, -20.0 * f, 950), 0.2 * f));
    }
    absl::StatusOr<std::vector<double>> lengths =
        MeanBoneLengths(*skeleton, poses);
    ASSERT_TRUE(lengths.ok());
    header.bone_length_template_mm = *lengths;
    absl::StatusOr<std::unique_ptr<DatasetWriter>> writer =
        DatasetWriter::Create((*dir_ / name).string(), header);
    ASSERT_TRUE(writer.ok()) << writer.status();
    int index = 0;
    for (const Clip& clip : clips) {
      for (int f = 0; f < kFramesPerSequence; ++f) {
        Frame frame = testing::RenderFrame(
            *skeleton, (*rigs_)[clip.rendered_in].cameras, poses[f]);
        frame.index = index++;
        frame.info.sequence = clip.sequence;
        frame.info.subject = clip.subject;
        frame.info.action = "walk";
        frame.info.frame_in_sequence = f;
        frame.info.rig = clip.labelled;
        frame.info.frame_rate_hz = clip.frame_rate_hz;
        ASSERT_TRUE((*writer)->Append(frame).ok());
      }
    }
    ASSERT_TRUE((*writer)->Close().ok());
  }

  static absl::StatusOr<ExperimentResult> Run(
      const std::string& config, std::vector<std::string> overrides = {}) {
    ExperimentRequest request;
    request.config_path = (*dir_ / (config + ".yaml")).string();
    request.output_dir = (*dir_ / ("out_" + config)).string();
    request.overrides = std::move(overrides);
    request.threads = 2;
    std::ostringstream progress;
    return RunExperiment(request, progress);
  }

  // The mean joint error of the last stage per subject, from the run's
  // predictions.h5.
  static std::map<std::string, double> ErrorPerSubject(
      const std::string& config) {
    absl::StatusOr<Predictions> predictions = ReadPredictionsFile(
        (*dir_ / ("out_" + config) / "predictions.h5").string());
    EXPECT_TRUE(predictions.ok()) << predictions.status();
    std::map<std::string, double> sum;
    std::map<std::string, int> count;
    if (!predictions.ok() || !predictions->ground_truth_mm.has_value())
      return sum;
    for (int64_t r = 0; r < predictions->num_frames(); ++r) {
      const std::string& subject = predictions->frame_info[r].subject;
      sum[subject] += testing::MeanJointError(
          predictions->joints_mm.back()[r], (*predictions->ground_truth_mm)[r]);
      ++count[subject];
    }
    for (auto& [subject, value] : sum) value /= count[subject];
    return sum;
  }

  static fs::path* dir_;
  static std::vector<CameraRig>* rigs_;
};
fs::path* RunRigsTest::dir_ = nullptr;
std::vector<CameraRig>* RunRigsTest::rigs_ = nullptr;

TEST_F(RunRigsTest, ReaderGivesEachSequenceItsRigAndRate) {
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader =
      DatasetReader::Open((*dir_ / "two_rigs.h5").string());
  ASSERT_TRUE(reader.ok()) << reader.status();
  ASSERT_EQ((*reader)->header().rigs.size(), 2u);
  EXPECT_EQ((*reader)->header().rigs[1].name, "S11");
  absl::StatusOr<Frame> first = (*reader)->ReadFrameMetadata(0);
  absl::StatusOr<Frame> last =
      (*reader)->ReadFrameMetadata(2 * kFramesPerSequence - 1);
  ASSERT_TRUE(first.ok() && last.ok());
  EXPECT_EQ(first->info.rig, 0);
  EXPECT_EQ(last->info.rig, 1);
  EXPECT_DOUBLE_EQ(first->info.frame_rate_hz, 60.0);
  EXPECT_DOUBLE_EQ(last->info.frame_rate_hz, 25.0);
  EXPECT_EQ((*reader)->header().CamerasOf(last->info)[0].center_in_world.x(),
            4000.0);
}

TEST_F(RunRigsTest, EachSubjectIsSolvedWithItsOwnRig) {
  absl::StatusOr<ExperimentResult> result = Run("two_rigs");
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->frames,
            2 * kFramesPerSequence);  // metrics over both subjects
  const std::map<std::string, double> error = ErrorPerSubject("two_rigs");
  ASSERT_EQ(error.size(), 2u);
  EXPECT_LT(error.at("S9"), 10.0);
  EXPECT_LT(error.at("S11"), 10.0);
  EXPECT_LT(result->stages.back().mpjpe_mm.back(), 10.0);  // the "all" column
}

TEST_F(RunRigsTest, TheWrongRigSpoilsTheAnswer) {
  absl::StatusOr<ExperimentResult> result = Run("swapped");
  ASSERT_TRUE(result.ok()) << result.status();
  const std::map<std::string, double> error = ErrorPerSubject("swapped");
  ASSERT_EQ(error.size(), 2u);
  EXPECT_GT(error.at("S9"), 100.0);
  EXPECT_GT(error.at("S11"), 100.0);
}

TEST_F(RunRigsTest, ASequenceStageNeedsAFrameRate) {
  absl::StatusOr<ExperimentResult> missing = Run("no_rate_sequence");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(missing.status().message(),
              HasSubstr("no_rate.h5: sequence 'S9_walk' has no frame rate"));
  EXPECT_THAT(missing.status().message(), HasSubstr("--set frame_rate_hz="));
  EXPECT_FALSE(
      fs::exists(*dir_ / "out_no_rate_sequence"));  // refused before any work

  // A shard checks its own clips: shard 2/2 holds S11_walk alone.
  ExperimentRequest second_shard;
  second_shard.config_path = (*dir_ / "no_rate_sequence.yaml").string();
  second_shard.output_dir = (*dir_ / "out_no_rate_shard").string();
  second_shard.shard_index = 1;
  second_shard.shard_count = 2;
  std::ostringstream progress;
  const absl::Status shard_status =
      RunExperiment(second_shard, progress).status();
  EXPECT_THAT(shard_status.message(), HasSubstr("sequence 'S11_walk'"));

  absl::StatusOr<ExperimentResult> given =
      Run("no_rate_sequence", {"frame_rate_hz=50"});
  EXPECT_TRUE(given.ok()) << given.status();
  absl::StatusOr<ExperimentResult> stored = Run("two_rigs_sequence");
  EXPECT_TRUE(stored.ok()) << stored.status();
  absl::StatusOr<ExperimentResult> frames_only =
      Run("no_rate");  // no sequence stage
  EXPECT_TRUE(frames_only.ok()) << frames_only.status();
}

}  // namespace
}  // namespace orpose
