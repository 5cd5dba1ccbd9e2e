// Threads, shards and windows of a run: the same results for any thread count, the merge of
// shards equal to the unsharded run, clear errors for shards that do not belong together,
// and a windowed sequence solve close to the whole-clip one.

#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "core/skeleton.h"
#include "experiments/experiment.h"
#include "experiments/run_output_check.h"
#include "experiments/run_stages.h"
#include "experiments/shards.h"
#include "experiments/sweep.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/dataset.h"
#include "io/predictions.h"
#include "io/skeleton_io.h"
#include "nlohmann/json.hpp"
#include "tests/testing/files.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

using testing::ReadFile;
using testing::WriteFile;

nlohmann::json ReadJson(const fs::path& path) { return nlohmann::json::parse(ReadFile(path)); }

// Two clips of 9 frames each, the heatmaps blurred by a second, weaker blob per joint so
// that the solvers have something to decide.
class RunScaleTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::MakeTempDir("run_scale"));
    absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
    ASSERT_TRUE(skeleton.ok()) << skeleton.status();
    DatasetHeader header = testing::SceneHeader(*skeleton, SingleRig(testing::RingCameras(4)));
    header.fps = 30.0;  // sequence_refine's temporal prior is per second
    std::vector<Eigen::Matrix3Xd> poses;
    for (int f = 0; f < 18; ++f) {
      poses.push_back(
          testing::StandingPose(*skeleton, Eigen::Vector3d(20.0 * f, 10.0 * f, 950), 0.1 * f));
    }
    absl::StatusOr<std::vector<double>> lengths = MeanBoneLengths(*skeleton, poses);
    ASSERT_TRUE(lengths.ok());
    header.bone_length_template_mm = *lengths;
    absl::StatusOr<std::unique_ptr<DatasetWriter>> writer =
        DatasetWriter::Create((*dir_ / "scene.h5").string(), header);
    ASSERT_TRUE(writer.ok()) << writer.status();
    for (int f = 0; f < 18; ++f) {
      Frame frame = testing::RenderFrame(*skeleton, header.rigs[0].cameras, poses[f]);
      for (int v = 0; v < 4; ++v) {
        for (int j = 0; j < skeleton->num_joints(); ++j) {
          const std::optional<Eigen::Vector2d> pixel = header.rigs[0].cameras[v].Project(
              poses[f].col(j) + Eigen::Vector3d(60.0, -40.0, 30.0 * v));
          if (pixel) testing::AddBlob(*pixel, 3.0, 0.6, v, j, &frame.heatmaps);
        }
      }
      frame.index = f;
      frame.info.sequence = f < 9 ? "walk" : "run";
      frame.info.subject = "s1";
      frame.info.action = frame.info.sequence;
      frame.info.frame_in_sequence = f % 9;
      frame.info.frame_rate_hz = 30.0;
      ASSERT_TRUE((*writer)->Append(frame).ok());
    }
    ASSERT_TRUE((*writer)->Close().ok());
    const std::string common = "dataset: " + (*dir_ / "scene.h5").string() +
                               "\nbone_lengths: dataset\nfusion: {type: orn_cross_view}\n";
    WriteFile(*dir_ / "frames.yaml",
              common +
                  "pipeline:\n"
                  "  - {type: triangulate}\n"
                  "  - {type: orpsm, bins: 8, recursive_levels: 3}\n"
                  "  - {type: ceres_refine}\n");
    WriteFile(*dir_ / "sequence.yaml",
              common +
                  "pipeline:\n"
                  "  - {type: triangulate}\n"
                  "  - {type: sequence_refine}\n");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }

  static ExperimentRequest Request(const std::string& config, const std::string& out,
                                   int threads) {
    ExperimentRequest request;
    request.config_path = (*dir_ / config).string();
    request.output_dir = (*dir_ / out).string();
    request.threads = threads;
    return request;
  }

  static ExperimentResult Run(const ExperimentRequest& request) {
    std::ostringstream progress;
    absl::StatusOr<ExperimentResult> result = RunExperiment(request, progress);
    EXPECT_TRUE(result.ok()) << result.status();
    return result.ok() ? *result : ExperimentResult{};
  }

  static fs::path* dir_;
};
fs::path* RunScaleTest::dir_ = nullptr;

// Every array of two predictions files, bit for bit.
void ExpectSamePredictions(const fs::path& a, const fs::path& b) {
  absl::StatusOr<Predictions> pa = ReadPredictionsFile(a.string());
  absl::StatusOr<Predictions> pb = ReadPredictionsFile(b.string());
  ASSERT_TRUE(pa.ok()) << pa.status();
  ASSERT_TRUE(pb.ok()) << pb.status();
  ASSERT_EQ(pa->stage_names, pb->stage_names);
  ASSERT_EQ(pa->frame_index, pb->frame_index);
  ASSERT_EQ(pa->ground_truth_mm.has_value(), pb->ground_truth_mm.has_value());
  for (int64_t f = 0; f < pa->num_frames(); ++f) {
    EXPECT_EQ(pa->frame_info[f].sequence, pb->frame_info[f].sequence);
    if (pa->ground_truth_mm) {
      EXPECT_TRUE((*pa->ground_truth_mm)[f].cwiseEqual((*pb->ground_truth_mm)[f]).all());
    }
    for (std::size_t s = 0; s < pa->stage_names.size(); ++s) {
      const Eigen::Matrix3Xd& ja = pa->joints_mm[s][f];
      const Eigen::Matrix3Xd& jb = pb->joints_mm[s][f];
      // Equal, or NaN in both (a frame the stage could not answer).
      EXPECT_TRUE((ja.array() == jb.array() || (ja.array().isNaN() && jb.array().isNaN())).all())
          << "stage " << s << " frame " << f;
      EXPECT_TRUE(pa->confidence[s][f].cwiseEqual(pb->confidence[s][f]).all());
    }
  }
}

// The figures of metrics.json and solver_summary.json that do not measure time.
nlohmann::json Figures(const fs::path& dir) {
  nlohmann::json metrics = ReadJson(dir / "metrics.json");
  metrics.erase("time_ms_per_frame");
  metrics.erase("threads");
  metrics.erase("wall_time_s");
  nlohmann::json summary = ReadJson(dir / "solver_summary.json");
  for (nlohmann::json& stage : summary["stages"]) stage.erase("time_ms_per_frame");
  return {{"metrics", metrics}, {"stages", summary["stages"]}};
}

TEST_F(RunScaleTest, EveryThreadCountGivesTheSameResults) {
  for (const std::string config : {"frames.yaml", "sequence.yaml"}) {
    for (int threads : {1, 2, 3}) {
      const ExperimentResult result =
          Run(Request(config, config + ".threads" + std::to_string(threads), threads));
      EXPECT_EQ(result.threads, threads);
      EXPECT_GT(result.read_time_ms_per_frame, 0.0);
      EXPECT_GT(result.wall_time_s, 0.0);
    }
    const fs::path one = *dir_ / (config + ".threads1");
    EXPECT_FALSE(Figures(one)["metrics"]["mpjpe_mm"]["Mean (All)"].is_null());
    for (int threads : {2, 3}) {
      const fs::path other = *dir_ / (config + ".threads" + std::to_string(threads));
      ExpectSamePredictions(one / "predictions.h5", other / "predictions.h5");
      EXPECT_EQ(Figures(one), Figures(other)) << config << " threads " << threads;
      EXPECT_EQ(ReadFile(one / "config.resolved.yaml"), ReadFile(other / "config.resolved.yaml"));
    }
    const nlohmann::json metrics = ReadJson(one / "metrics.json");
    EXPECT_TRUE(metrics["time_ms_per_frame"].contains("read"));
    EXPECT_EQ(metrics["threads"], 1);
  }
}

// Shards of both configs (the sequence one with clips never split), merged in any order.
TEST_F(RunScaleTest, MergedShardsEqualTheUnshardedRun) {
  for (const std::string config : {"frames.yaml", "sequence.yaml"}) {
    Run(Request(config, config + ".whole", 2));
    // Three shards of frames; the two clips of the sequence config (9 frames each) over two
    // shards, the cut at frame 9 whole clips.
    const int shards = config == "sequence.yaml" ? 2 : 3;
    std::vector<std::string> shard_dirs;
    for (int k = 0; k < shards; ++k) {
      ExperimentRequest request = Request(config, config + ".sharded", 1);
      request.shard_index = k;
      request.shard_count = shards;
      Run(request);
      shard_dirs.insert(shard_dirs.begin(), ShardOutputDir(request.output_dir, k, shards));
      EXPECT_TRUE(IsCompleteRunOutput(shard_dirs.front()));
    }
    const nlohmann::json first = ReadJson(fs::path(shard_dirs.back()) / "shard.json");
    EXPECT_EQ(first["rows"], nlohmann::json({0, shards == 2 ? 9 : 6}));
    if (config == "sequence.yaml") {
      ExperimentRequest request = Request(config, config + ".too_many", 1);
      request.shard_index = 1;  // the cuts at 6 and 12 both move to 9
      request.shard_count = 3;
      std::ostringstream progress;
      EXPECT_THAT(RunExperiment(request, progress).status().message(),
                  HasSubstr("clips are never split"));
    }
    const fs::path merged = *dir_ / (config + ".merged");
    absl::StatusOr<ExperimentResult> result = MergeShards(merged.string(), shard_dirs);
    ASSERT_TRUE(result.ok()) << result.status();
    const fs::path whole = *dir_ / (config + ".whole");
    ExpectSamePredictions(whole / "predictions.h5", merged / "predictions.h5");
    EXPECT_EQ(Figures(whole), Figures(merged)) << config;
    EXPECT_EQ(ReadFile(whole / "config.resolved.yaml"), ReadFile(merged / "config.resolved.yaml"));
    EXPECT_FALSE(fs::exists(merged / "shard.json"));
  }
}

TEST_F(RunScaleTest, MergeRefusesShardsThatDoNotBelongTogether) {
  auto shard = [&](const std::string& out, int k, int n,
                   const std::vector<std::string>& overrides = {}) {
    ExperimentRequest request = Request("frames.yaml", out, 1);
    request.shard_index = k;
    request.shard_count = n;
    request.overrides = overrides;
    Run(request);
    return ShardOutputDir(request.output_dir, k, n);
  };
  const std::string a1 = shard("a", 0, 2), a2 = shard("a", 1, 2);
  const std::string merged = (*dir_ / "refused").string();

  absl::StatusOr<ExperimentResult> missing = MergeShards(merged, {a1});
  EXPECT_EQ(missing.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(missing.status().message(), HasSubstr("shard 2/2 is missing"));

  absl::StatusOr<ExperimentResult> twice = MergeShards(merged, {a1, a2, a1});
  EXPECT_EQ(twice.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(twice.status().message(), HasSubstr("both are shard 1/2"));

  const std::string b2 = shard("b", 1, 2, {"pipeline[1].bins=6"});
  absl::StatusOr<ExperimentResult> config = MergeShards(merged, {a1, b2});
  EXPECT_THAT(config.status().message(), HasSubstr("different configs"));
  EXPECT_THAT(config.status().message(), HasSubstr(b2));

  const std::string c3 = shard("c", 2, 3);
  EXPECT_THAT(MergeShards(merged, {a1, c3}).status().message(), HasSubstr("different runs"));

  // A shard built by other code: its recorded build differs.
  const std::string d2 = shard("d", 1, 2);
  nlohmann::json record = ReadJson(fs::path(d2) / "shard.json");
  record["code_version"] = "0123abcd";
  WriteFile(fs::path(d2) / "shard.json", record.dump(2));
  absl::StatusOr<ExperimentResult> code = MergeShards(merged, {a1, d2});
  EXPECT_THAT(code.status().message(), HasSubstr("different code versions"));

  // The dataset regenerated between two shards (here: its modification time changed).
  const fs::path dataset = *dir_ / "scene.h5";
  fs::last_write_time(dataset, fs::last_write_time(dataset) + std::chrono::seconds(10));
  const std::string e2 = shard("e", 1, 2);
  EXPECT_THAT(MergeShards(merged, {a1, e2}).status().message(), HasSubstr("different datasets"));

  // An incomplete shard output.
  fs::remove(fs::path(a2) / "metrics.json");
  absl::StatusOr<ExperimentResult> incomplete = MergeShards(merged, {a1, a2});
  EXPECT_THAT(incomplete.status().message(), HasSubstr("metrics.json is missing"));
  EXPECT_FALSE(fs::exists(merged));
}

TEST(ShardRangeTest, SlicesCoverTheRowsAndNeverSplitAClip) {
  const std::vector<std::string> labels = {"a", "a", "a", "b", "b", "c", "c", "c", "c", "c"};
  // Cuts at 3 (a clip start) and 6 (moved back to the nearer start, 5).
  const std::vector<std::pair<std::size_t, std::size_t>> expected = {{0, 3}, {3, 5}, {5, 10}};
  for (int k = 0; k < 3; ++k) {
    absl::StatusOr<std::pair<std::size_t, std::size_t>> range = ShardRange(10, labels, k, 3);
    ASSERT_TRUE(range.ok()) << range.status();
    EXPECT_EQ(*range, expected[k]);
  }
  // Four shards: the cuts at 5 and 7 both go to 5.
  EXPECT_THAT(ShardRange(10, labels, 2, 4).status().message(), HasSubstr("no frames left"));
  EXPECT_EQ(ShardRange(10, {}, 1, 3)->first, 3u);
  EXPECT_THAT(ShardRange(2, {}, 0, 3).status().message(), HasSubstr("no frames left"));
  int index = 0, count = 0;
  EXPECT_TRUE(ParseShard("2/5", "--shard", &index, &count).ok());
  EXPECT_EQ(index, 1);
  EXPECT_EQ(count, 5);
  for (const char* bad : {"0/3", "4/3", "3", "a/b", "1/0"}) {
    EXPECT_THAT(ParseShard(bad, "--shard", &index, &count).message(), HasSubstr("--shard"));
  }
}

TEST(SequenceWindowsTest, WindowsCoverTheClipAndSplitOverlapsInTheMiddle) {
  EXPECT_EQ(SequenceWindows(50, 0, 0).size(), 1u);
  EXPECT_EQ(SequenceWindows(50, 60, 10).size(), 1u);
  const std::vector<SequenceWindow> windows = SequenceWindows(100, 40, 10);
  ASSERT_EQ(windows.size(), 3u);  // [0, 40), [30, 70), [60, 100)
  std::size_t next = 0;
  for (const SequenceWindow& window : windows) {
    EXPECT_EQ(window.end - window.begin, 40u);
    EXPECT_EQ(window.keep_begin, next);
    EXPECT_LE(window.begin, window.keep_begin);
    EXPECT_LE(window.keep_end, window.end);
    next = window.keep_end;
  }
  EXPECT_EQ(next, 100u);
  EXPECT_EQ(windows[0].keep_end, 35u);
  EXPECT_EQ(windows[2].begin, 60u);
}

// Windows of 6 frames overlapping by 2 against whole 9-frame clips: the temporal terms
// reach only a few frames, so the poses agree to within 2.5 mm (the stated tolerance; 1.4 mm
// measured).
TEST_F(RunScaleTest, WindowedSequenceSolveMatchesTheWholeClip) {
  Run(Request("sequence.yaml", "clips.whole", 2));
  ExperimentRequest windowed = Request("sequence.yaml", "clips.windowed", 2);
  windowed.overrides = {"sequence={window: 6, overlap: 2}"};
  Run(windowed);
  absl::StatusOr<Predictions> whole = ReadPredictionsFile((*dir_ / "clips.whole/predictions.h5").string());
  absl::StatusOr<Predictions> parts =
      ReadPredictionsFile((*dir_ / "clips.windowed/predictions.h5").string());
  ASSERT_TRUE(whole.ok() && parts.ok());
  double worst = 0.0;
  for (int64_t f = 0; f < whole->num_frames(); ++f) {
    worst = std::max(worst, (whole->joints_mm[1][f] - parts->joints_mm[1][f]).colwise().norm().maxCoeff());
  }
  EXPECT_LT(worst, 2.5);
  const nlohmann::json summary = ReadJson(*dir_ / "clips.windowed/solver_summary.json");
  EXPECT_EQ(summary["stages"][1]["solves"], 4);  // two windows per clip

  ExperimentRequest bad = Request("sequence.yaml", "clips.bad", 1);
  bad.overrides = {"sequence={window: 150}"};  // the default overlap, 100, is too long
  std::ostringstream progress;
  const absl::Status status = RunExperiment(bad, progress).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("sequence.overlap"));
}

// Sequence stages pass frames on while the clip is still coming in: with windows of 4 frames
// overlapping by 1 (step 3) and one thread, a frame leaves once the window after the one
// that answers it has started, so at most (step + window) / 2 + step = 6 of a clip's 9 frames
// wait at any time; frames leave in order; any thread count gives the same poses.
TEST_F(RunScaleTest, SequenceStagesStreamWindowsInOrder) {
  ExperimentRequest request = Request("sequence.yaml", "stream.unused", 1);
  request.overrides = {"sequence={window: 4, overlap: 1}"};
  absl::StatusOr<ExperimentConfig> config = LoadExperimentConfig(request);
  ASSERT_TRUE(config.ok()) << config.status();
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader = DatasetReader::Open(config->dataset_path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  absl::StatusOr<Skeleton> skeleton = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(skeleton.ok());
  const DatasetHeader& header = (*reader)->header();
  ASSERT_TRUE(header.bone_length_template_mm.has_value());
  const RunContext context{*skeleton, header.rigs, *header.bone_length_template_mm, 0.0, nullptr};
  std::vector<int64_t> rows(18);
  std::iota(rows.begin(), rows.end(), 0);

  std::vector<std::vector<Eigen::Matrix3Xd>> poses_by_threads;
  for (int threads : {1, 2, 3}) {
    config->threads = threads;
    std::vector<int64_t> passed_on;
    std::vector<Eigen::Matrix3Xd> poses;
    std::size_t frames_in = 0, most_waiting = 0;
    SequenceStages stages =
        SequenceStages::Create(*config, context, [&](FrameOutput frame) {
          passed_on.push_back(frame.row);
          EXPECT_TRUE(frame.has_pose[1]) << "row " << frame.row;
          poses.push_back(frame.poses[1].joints);
          return absl::OkStatus();
        });
    const FrameSink counted = [&](FrameOutput frame) {
      ++frames_in;
      most_waiting = std::max(most_waiting, frames_in - passed_on.size());
      return stages.input()(std::move(frame));
    };
    std::ostringstream progress;
    absl::StatusOr<StageOutputs> outputs =
        RunFrameStages(*config, context, reader->get(), rows, counted, progress);
    ASSERT_TRUE(outputs.ok()) << outputs.status();
    ASSERT_TRUE(stages.Finish(progress, &*outputs).ok());
    EXPECT_EQ(passed_on, rows) << "threads " << threads;
    if (threads == 1) {
      EXPECT_LE(most_waiting, 7u);  // 6 waiting, plus the one coming in
    }
    EXPECT_EQ(outputs->logs[1].solves, 6);           // windows [0, 4) [3, 7) [5, 9) per clip
    EXPECT_EQ(outputs->logs[1].failed_frames, 0);
    poses_by_threads.push_back(poses);
  }
  for (std::size_t t = 1; t < poses_by_threads.size(); ++t) {
    ASSERT_EQ(poses_by_threads[t].size(), poses_by_threads[0].size());
    for (std::size_t f = 0; f < poses_by_threads[0].size(); ++f) {
      EXPECT_TRUE(poses_by_threads[t][f].cwiseEqual(poses_by_threads[0][f]).all()) << "frame " << f;
    }
  }
}

// A 2 × 2 grid: four runs in odometer order, one comparison row each; a second sweep skips
// the complete runs and re-runs the one whose outputs were damaged.
TEST_F(RunScaleTest, SweepRunsTheGridAndSkipsCompleteRuns) {
  SweepRequest request;
  request.configs = {(*dir_ / "frames.yaml").string()};
  request.grids = {"pipeline[1].bins=[6, 8]", "fusion.type=[none, orn_cross_view]"};
  request.overrides = {"pipeline=[{type: triangulate}, {type: orpsm, recursive_levels: 2}]"};
  request.output_dir = (*dir_ / "sweep").string();
  request.threads = 2;
  absl::StatusOr<std::vector<SweepRun>> runs = ExpandSweep(request);
  ASSERT_TRUE(runs.ok()) << runs.status();
  ASSERT_EQ(runs->size(), 4u);
  EXPECT_EQ(runs->at(1).label, "frames pipeline[1].bins=6 fusion.type=orn_cross_view");
  EXPECT_EQ(runs->at(2).overrides.back(), "fusion.type=none");
  std::ostringstream progress;
  ASSERT_TRUE(RunSweep(request, progress).ok());
  const std::string csv = ReadFile(*dir_ / "sweep/sweep.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  EXPECT_THAT(ReadFile(*dir_ / "sweep/sweep.md"), HasSubstr("| frames pipeline[1].bins=8 fusion.type=none |"));
  for (const SweepRun& run : *runs) EXPECT_TRUE(RunIsUpToDate(run, ""));

  fs::remove(fs::path(runs->at(3).output_dir) / "metrics.md");
  std::ostringstream again;
  ASSERT_TRUE(RunSweep(request, again).ok());
  EXPECT_THAT(again.str(), HasSubstr("run 1/4 frames pipeline[1].bins=6 fusion.type=none: up to date"));
  EXPECT_THAT(again.str(), ::testing::Not(HasSubstr("run 4/4 frames pipeline[1].bins=8 fusion.type=orn_cross_view: up to date")));
  EXPECT_TRUE(IsCompleteRunOutput(runs->at(3).output_dir));

  request.overrides.push_back("bone_lengths=dataset");  // same config text, new --set list
  EXPECT_TRUE(RunIsUpToDate(ExpandSweep(request)->front(), ""));
  request.grids = {"pipeline[1].bins=8"};
  EXPECT_THAT(ExpandSweep(request).status().message(), HasSubstr("--grid pipeline[1].bins=8"));
}

}  // namespace
}  // namespace orpose
