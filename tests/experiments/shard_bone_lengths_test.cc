// Shards of a run with `bone_lengths: estimate` and a sequence stage estimating its own limb
// lengths: every shard estimates from the whole selection, and the merge writes the same
// estimates (solver_summary.json's `estimated_bone_lengths` and the stage's
// `estimated_bone_lengths_mm`) and predictions as the unsharded run; shards whose estimates
// differ are refused. The first pass gives the same lengths, bit for bit, on any number of
// threads.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "experiments/experiment.h"
#include "experiments/run_bone_lengths.h"
#include "experiments/shards.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/config.h"
#include "io/dataset.h"
#include "io/predictions.h"
#include "nlohmann/json.hpp"
#include "sim/synthesize.h"
#include "solvers/pose_solver.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

void WriteJson(const fs::path& path, const nlohmann::json& json) {
  std::ofstream(path) << json.dump(2);
}

// metrics.json and solver_summary.json without the times.
nlohmann::json Figures(const fs::path& dir) {
  nlohmann::json metrics = ReadJson(dir / "metrics.json");
  for (const char* key : {"time_ms_per_frame", "threads", "wall_time_s"}) metrics.erase(key);
  nlohmann::json summary = ReadJson(dir / "solver_summary.json");
  for (nlohmann::json& stage : summary["stages"]) stage.erase("time_ms_per_frame");
  return {{"metrics", metrics}, {"summary", summary}};
}

// Two clips of the built-in motion (1 s walk, 0.5 s reach, 0.5 s crouch, every 2nd frame of
// 30 fps: 30 frames each), one subject, simulated with configs/sim/builtin.yaml.
class ShardBoneLengthsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("orpose_shard_bone_lengths_test_" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    const std::string durations =
        "walk_seconds: 1, reach_seconds: 0.5, crouch_seconds: 0.5, walk_speed_mm_per_s: 1100, "
        "path_radius_mm: 1200";
    const std::vector<std::string> overrides = {
        "motion.sources[0]={format: builtin, name: first, subject: builtin, action: a, "
        "joint_map: builtin, fps: 30, " + durations + "}",
        "motion.sources[1]={format: builtin, name: second, subject: builtin, action: b, "
        "joint_map: builtin, fps: 30, " + durations + "}"};
    std::ostringstream report;
    const absl::Status status = sim::Synthesize(ConfigDir() + "/sim/builtin.yaml", overrides,
                                                (*dir_ / "builtin.h5").string(), report);
    ASSERT_TRUE(status.ok()) << status;
    std::ofstream(*dir_ / "run.yaml")
        << "dataset: " << (*dir_ / "builtin.h5").string()
        << "\nbone_lengths: estimate\n"
           "pipeline:\n"
           "  - {type: triangulate}\n"
           "  - {type: sequence_refine, limb_length: {estimate: true}}\n";
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }

  static absl::StatusOr<ExperimentResult> Run(const std::string& out, int shard, int shards,
                                              int threads) {
    ExperimentRequest request;
    request.config_path = (*dir_ / "run.yaml").string();
    request.output_dir = (*dir_ / out).string();
    request.threads = threads;
    request.shard_index = shard;
    request.shard_count = shards;
    std::ostringstream progress;
    return RunExperiment(request, progress);
  }

  static fs::path* dir_;
};
fs::path* ShardBoneLengthsTest::dir_ = nullptr;

TEST_F(ShardBoneLengthsTest, MergedShardsCarryTheEstimatedLengths) {
  absl::StatusOr<ExperimentResult> whole = Run("whole", 0, 1, 2);
  ASSERT_TRUE(whole.ok()) << whole.status();
  std::vector<std::string> shard_dirs;
  for (int k = 0; k < 2; ++k) {
    absl::StatusOr<ExperimentResult> shard = Run("sharded", k, 2, 1);
    ASSERT_TRUE(shard.ok()) << shard.status();
    shard_dirs.push_back(ShardOutputDir((*dir_ / "sharded").string(), k, 2));
  }
  const fs::path merged = *dir_ / "merged";
  absl::StatusOr<ExperimentResult> result = MergeShards(merged.string(), shard_dirs);
  ASSERT_TRUE(result.ok()) << result.status();

  // Both kinds of estimate are there, the first pass's from all 60 frames (each shard solves
  // one clip of 30).
  const nlohmann::json summary = ReadJson(*dir_ / "whole" / "solver_summary.json");
  const nlohmann::json& first_pass = summary["estimated_bone_lengths"]["builtin"];
  ASSERT_TRUE(first_pass.is_object()) << summary.dump();
  long most_confident = 0;
  for (const auto& [bone, frames] : first_pass["confident_frames"].items()) {
    most_confident = std::max(most_confident, frames.get<long>());
  }
  EXPECT_GT(most_confident, 30);
  EXPECT_TRUE(summary["stages"][1]["estimated_bone_lengths_mm"]["builtin"].is_object())
      << summary.dump();

  EXPECT_EQ(Figures(*dir_ / "whole"), Figures(merged));
  absl::StatusOr<Predictions> a = ReadPredictionsFile((*dir_ / "whole/predictions.h5").string());
  absl::StatusOr<Predictions> b = ReadPredictionsFile((merged / "predictions.h5").string());
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->num_frames(), 60);
  ASSERT_EQ(a->frame_index, b->frame_index);
  for (std::size_t s = 0; s < a->stage_names.size(); ++s) {
    for (int64_t f = 0; f < a->num_frames(); ++f) {
      EXPECT_TRUE(a->joints_mm[s][f].cwiseEqual(b->joints_mm[s][f]).all())
          << "stage " << s << " frame " << f;
    }
  }

  // A shard whose first pass found other lengths does not belong to this run.
  nlohmann::json record = ReadJson(fs::path(shard_dirs[1]) / "shard.json");
  record["estimated_bone_lengths"]["builtin"]["lengths_mm"][0] = 1.0;
  WriteJson(fs::path(shard_dirs[1]) / "shard.json", record);
  const absl::Status refused = MergeShards((*dir_ / "refused").string(), shard_dirs).status();
  EXPECT_EQ(refused.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(refused.message(), HasSubstr("different bone-length estimates"));
  EXPECT_THAT(refused.message(), HasSubstr(shard_dirs[1]));
  EXPECT_FALSE(fs::exists(*dir_ / "refused"));
}

// The first pass on 1, 2 and 3 threads against frame-by-frame AddFrame on this thread.
TEST_F(ShardBoneLengthsTest, FirstPassIsTheSameOnAnyThreadCount) {
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader =
      DatasetReader::Open((*dir_ / "builtin.h5").string());
  ASSERT_TRUE(reader.ok()) << reader.status();
  const DatasetHeader& header = (*reader)->header();
  absl::StatusOr<Skeleton> skeleton = LoadDatasetSkeleton(header, (*reader)->path());
  ASSERT_TRUE(skeleton.ok()) << skeleton.status();
  const std::vector<double>& template_mm = *header.bone_length_template_mm;
  std::vector<int64_t> rows;
  for (int64_t row = 0; row < (*reader)->num_frames(); row += 2) rows.push_back(row);
  rows.push_back(1);  // any order of rows

  BoneLengthEstimator serial(*skeleton, BoneLengthEstimateOptions{});
  for (const int64_t row : rows) {
    absl::StatusOr<Frame> frame = (*reader)->ReadFrame(row);
    ASSERT_TRUE(frame.ok()) << frame.status();
    serial.AddFrame(BoneLengthGroup(frame->info), header.rigs[frame->info.rig].cameras,
                    ExtractObservations(*frame).peaks);
  }
  const std::map<std::string, BoneLengthEstimator::Estimate> expected =
      serial.Estimates(template_mm);
  ASSERT_EQ(expected.size(), 1u);
  EXPECT_NE(expected.at("builtin").lengths_mm, template_mm);  // some bones were estimated
  for (int threads : {1, 2, 3}) {
    absl::StatusOr<std::map<std::string, BoneLengthEstimator::Estimate>> estimates =
        EstimateRunBoneLengths(*skeleton, header.rigs, template_mm, reader->get(), rows, threads);
    ASSERT_TRUE(estimates.ok()) << estimates.status();
    ASSERT_EQ(estimates->size(), 1u);
    const BoneLengthEstimator::Estimate& estimate = estimates->at("builtin");
    EXPECT_EQ(estimate.lengths_mm, expected.at("builtin").lengths_mm) << threads << " threads";
    EXPECT_EQ(estimate.samples, expected.at("builtin").samples) << threads << " threads";
  }
  // A row past the end fails the pass, with the reader's message.
  rows.push_back((*reader)->num_frames());
  EXPECT_FALSE(EstimateRunBoneLengths(*skeleton, header.rigs, template_mm, reader->get(), rows, 2)
                   .ok());
}

}  // namespace
}  // namespace orpose
