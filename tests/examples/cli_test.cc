// The `orpose` command line end to end: a small dataset rendered from a known pose, the
// `run` command over it, and the exit code and message of each kind of bad input.

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/skeleton.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/dataset.h"
#include "io/skeleton_io.h"
#include "nlohmann/json.hpp"
#include "tests/testing/cli.h"
#include "tests/testing/files.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

using testing::CommandResult;
using testing::ReadFile;
using testing::RunCli;
using testing::WriteFile;

class CliTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::MakeTempDir("cli"));
    const absl::Status scene = testing::WriteSceneDataset((*dir_ / "scene.h5").string(), 6);
    ASSERT_TRUE(scene.ok()) << scene;
    WriteFile(*dir_ / "run.yaml",
              "dataset: " + (*dir_ / "scene.h5").string() +
                  "\n"
                  "bone_lengths: dataset\n"
                  "fusion: {type: none}\n"
                  "pipeline:\n"
                  "  - type: triangulate\n"
                  "    inlier_threshold_px: 25\n");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* CliTest::dir_ = nullptr;

TEST_F(CliTest, RunWritesEveryOutputWithTheDocumentedKeys) {
  const fs::path out = *dir_ / "out";
  const CommandResult result =
      RunCli("run --config " + (*dir_ / "run.yaml").string() + " --out " + out.string());
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, HasSubstr("Mean (All)"));
  for (const char* name : {"predictions.h5", "metrics.json", "metrics.md",
                           "config.resolved.yaml", "solver_summary.json"}) {
    EXPECT_TRUE(fs::exists(out / name)) << name;
  }
  const nlohmann::ordered_json json = nlohmann::ordered_json::parse(ReadFile(out / "metrics.json"));
  EXPECT_EQ(json["frames"], 6);
  EXPECT_EQ(json["pipeline"], nlohmann::ordered_json::array({"triangulate"}));
  for (const char* key : {"frames", "pipeline", "mpjpe_mm", "pa_mpjpe_mm", "pckh",
                          "outside_crop_share", "time_ms_per_frame", "threads", "wall_time_s"}) {
    EXPECT_TRUE(json.contains(key)) << key;
  }
  EXPECT_EQ(json.size(), 9u);
  for (const char* threshold : {"1/2", "1/6", "1/12"}) {
    EXPECT_TRUE(json["pckh"].contains(threshold)) << threshold;
    EXPECT_TRUE(json["pckh"][threshold].contains("Mean (Six)")) << threshold;
  }
  for (const char* key : {"read", "fusion", "triangulate", "total"}) {
    EXPECT_TRUE(json["time_ms_per_frame"][key].is_number()) << key;
  }
  // The nine groups in the paper's order.
  std::vector<std::string> groups;
  for (const auto& [group, value] : json["mpjpe_mm"].items()) groups.push_back(group);
  EXPECT_THAT(groups, ::testing::ElementsAre("Hip", "Knee", "Ankle", "Shoulder", "Elbow",
                                             "Wrist", "Mean (Six)", "Others", "Mean (All)"));
  // Noise-free heatmaps: the joints are within the quarter-pixel quantisation of the peaks
  // (a heatmap pixel is about 30 mm here), well under a centimetre.
  EXPECT_LT(json["mpjpe_mm"]["Mean (All)"].get<double>(), 8.0);
  // No temporary file is left beside the outputs.
  for (const auto& entry : fs::directory_iterator(out)) {
    EXPECT_THAT(entry.path().filename().string(), ::testing::Not(HasSubstr(".tmp")));
  }
}

TEST_F(CliTest, OverridesAreAppliedAndRecordedInTheResolvedConfig) {
  const fs::path out = *dir_ / "out_set";
  const CommandResult result = RunCli("run --config " + (*dir_ / "run.yaml").string() +
                                      " --out " + out.string() +
                                      " --set pipeline[0].inlier_threshold_px=40" +
                                      " --set 'frames={start: 2, count: 3}'");
  ASSERT_EQ(result.exit_code, 0) << result.output;
  EXPECT_EQ(nlohmann::json::parse(ReadFile(out / "metrics.json"))["frames"], 3);
  const std::string resolved = ReadFile(out / "config.resolved.yaml");
  EXPECT_THAT(resolved, HasSubstr("inlier_threshold_px: 40"));
}

TEST_F(CliTest, MisspelledKeyExitsTwoNamingKeyAndLine) {
  WriteFile(*dir_ / "typo.yaml", "dataset: " + (*dir_ / "scene.h5").string() +
                                     "\npipeline:\n  - type: triangulate\n"
                                     "    inlier_treshold_px: 25\n");
  const CommandResult result = RunCli("run --config " + (*dir_ / "typo.yaml").string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.output, HasSubstr("typo.yaml:4: pipeline[0].inlier_treshold_px"));
}

TEST_F(CliTest, UnknownSolverListsTheKnownOnes) {
  const CommandResult result = RunCli("run --config " + (*dir_ / "run.yaml").string() +
                                      " --set 'pipeline[0]={type: triangulat}'");
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.output, HasSubstr("unknown solver 'triangulat'; known: triangulate"));
}

TEST_F(CliTest, TruncatedDatasetExitsTwoNamingTheFile) {
  const fs::path truncated = *dir_ / "truncated.h5";
  const std::string bytes = ReadFile(*dir_ / "scene.h5");
  {
    std::ofstream out(truncated, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 2));
  }
  const CommandResult result = RunCli("run --config " + (*dir_ / "run.yaml").string() +
                                      " --data " + truncated.string() + " --out " +
                                      (*dir_ / "out_truncated").string());
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_THAT(result.output, HasSubstr(truncated.string()));
  EXPECT_FALSE(fs::exists(*dir_ / "out_truncated" / "metrics.json"));
}

TEST_F(CliTest, MissingFilesAndFlagsExitTwo) {
  EXPECT_EQ(RunCli("run --config /nonexistent.yaml").exit_code, 2);
  EXPECT_EQ(RunCli("run").exit_code, 2);
  EXPECT_EQ(RunCli("run --config " + (*dir_ / "run.yaml").string() + " --set nonsense").exit_code,
            2);
  EXPECT_EQ(RunCli("run --confg x.yaml").exit_code, 2);
  EXPECT_EQ(RunCli("frobnicate").exit_code, 2);
  const CommandResult help = RunCli("--help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.output, HasSubstr("orpose run"));
}

}  // namespace
}  // namespace orpose

namespace orpose {
namespace {

TEST_F(CliTest, InfoSummarisesADatasetAndRejectsATruncatedOne) {
  const CommandResult info = RunCli("info --data " + (*dir_ / "scene.h5").string());
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_THAT(info.output, HasSubstr("totalcapture16"));
  EXPECT_THAT(info.output, HasSubstr("frames"));
  const fs::path truncated = *dir_ / "info_truncated.h5";
  const std::string bytes = ReadFile(*dir_ / "scene.h5");
  {
    std::ofstream out(truncated, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size() / 3));
  }
  const CommandResult bad = RunCli("info --data " + truncated.string());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_THAT(bad.output, HasSubstr(truncated.string()));
}

}  // namespace
}  // namespace orpose
