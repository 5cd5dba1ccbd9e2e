// The reproducers of issue 14 (docs/reliability.md) at the command line: each input a hostile
// user could give exits 0 or 2 with a message naming the file and the field, never a crash,
// and a run's result directory holds one complete set.

#include <sys/resource.h>
#include <sys/wait.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/skeleton.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/dataset.h"
#include "io/predictions.h"
#include "io/skeleton_io.h"
#include "tests/testing/cli.h"
#include "tests/testing/files.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

using testing::CommandResult;
using testing::ReadFile;
using testing::RunCli;
using testing::WriteFile;

class CliReliabilityTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::MakeTempDir("cli_reliability"));
    const absl::Status scene = testing::WriteSceneDataset(Data().string(), 3);
    ASSERT_TRUE(scene.ok()) << scene;
    WriteFile(Config(), "dataset: " + Data().string() +
                            "\nbone_lengths: dataset\nfusion: {type: none}\n"
                            "pipeline:\n  - {type: triangulate}\n");
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path Data() { return *dir_ / "scene.h5"; }
  static fs::path Config() { return *dir_ / "run.yaml"; }
  static std::string Run(const std::string& extra) {
    return "run --config " + Config().string() + " " + extra;
  }
  static fs::path* dir_;
};
fs::path* CliReliabilityTest::dir_ = nullptr;

// Class 3: trivial command lines.
TEST_F(CliReliabilityTest, DashesDirectoriesAndLongNamesExitTwo) {
  for (const char* arguments : {"info --", "info -", "info ---", "run --config /"}) {
    const CommandResult result = RunCli(arguments);
    EXPECT_EQ(result.exit_code, 2) << arguments << ": " << result.output;
  }
  const CommandResult directory = RunCli("run --config " + dir_->string());
  EXPECT_EQ(directory.exit_code, 2) << directory.output;
  EXPECT_THAT(directory.output, HasSubstr("not a regular file"));
  const std::string long_name(300, 'a');
  const CommandResult too_long = RunCli("run --config " + long_name + ".yaml");
  EXPECT_EQ(too_long.exit_code, 2) << too_long.output;
  EXPECT_THAT(too_long.output, HasSubstr(long_name));
}

TEST_F(CliReliabilityTest, BadFlagValuesExitTwoNamingTheFlag) {
  const CommandResult frame = RunCli("figure --data " + Data().string() + " --frame 99999999999");
  EXPECT_EQ(frame.exit_code, 2) << frame.output;
  EXPECT_THAT(frame.output, HasSubstr("--frame"));
  const CommandResult boolean = RunCli("synth --config x.yaml --dry_run=maybe");
  EXPECT_EQ(boolean.exit_code, 2) << boolean.output;
  EXPECT_THAT(boolean.output, HasSubstr("--dry_run"));
  const CommandResult missing = RunCli("figure --data");
  EXPECT_EQ(missing.exit_code, 2) << missing.output;
}

TEST_F(CliReliabilityTest, NegativeFlagValueIsAValueNotAFlag) {
  const fs::path png = *dir_ / "figure.png";
  const CommandResult result =
      RunCli("figure --data " + Data().string() + " --view -1 --out " + png.string());
  EXPECT_EQ(result.exit_code, 0) << result.output;
  EXPECT_THAT(result.output, Not(HasSubstr("unknown flag")));
  EXPECT_TRUE(fs::exists(png));
}

// Class 6: duplicate keys and second documents.
TEST_F(CliReliabilityTest, DuplicateKeysAndSecondDocumentsAreRefused) {
  const fs::path duplicate = *dir_ / "duplicate.yaml";
  WriteFile(duplicate, ReadFile(Config()) + "fusion: {type: orn_cross_view}\n");
  const CommandResult result = RunCli("run --config " + duplicate.string());
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("duplicate.yaml:6: invalid YAML: duplicate key 'fusion' "
                                       "(first at line 3)"));
  const fs::path two = *dir_ / "two_documents.yaml";
  WriteFile(two, ReadFile(Config()) + "---\nfusion: {type: none}\n");
  const CommandResult second = RunCli("run --config " + two.string());
  EXPECT_EQ(second.exit_code, 2) << second.output;
  EXPECT_THAT(second.output, HasSubstr("two_documents.yaml: a second YAML document"));
}

// Class 7: alias bombs in --set and in files, and deep nesting.
TEST_F(CliReliabilityTest, AliasesAndDeepNestingAreRefusedAtOnce) {
  std::string bomb = "{a0: &a0 [x, x, x, x, x, x, x, x, x, x]";
  for (int level = 1; level < 12; ++level) {
    const std::string previous = "*a" + std::to_string(level - 1);
    bomb += ", a" + std::to_string(level) + ": &a" + std::to_string(level) + " [" + previous +
            ", " + previous + ", " + previous + ", " + previous + ", " + previous + ", " +
            previous + ", " + previous + ", " + previous + ", " + previous + "]";
  }
  bomb += "}";
  const CommandResult set = RunCli(Run("--set 'fusion=" + bomb + "'"));
  EXPECT_EQ(set.exit_code, 2) << set.output.substr(0, 300);
  EXPECT_THAT(set.output, HasSubstr("--set fusion:1: invalid YAML: aliases"));
  const fs::path deep = *dir_ / "deep.yaml";
  WriteFile(deep, ReadFile(Config()) + "outputs: " + std::string(100000, '[') +
                      std::string(100000, ']') + "\n");
  const CommandResult nested = RunCli("run --config " + deep.string());
  EXPECT_EQ(nested.exit_code, 2) << nested.output.substr(0, 300);
  EXPECT_THAT(nested.output, HasSubstr("deep.yaml:6: invalid YAML: nested deeper than 64"));
}

// Class 13: messages that name the file and the key.
TEST_F(CliReliabilityTest, MessagesNameTheFileAndTheKey) {
  const CommandResult bones = RunCli(Run("--set bone_lengths=nope.yaml"));
  EXPECT_EQ(bones.exit_code, 2);
  EXPECT_THAT(bones.output, HasSubstr("run.yaml (--set): bone_lengths: nope.yaml: cannot open"));
  const CommandResult dataset = RunCli(Run("--set dataset="));
  EXPECT_EQ(dataset.exit_code, 2);
  EXPECT_THAT(dataset.output, HasSubstr("run.yaml (--set): dataset: expected a dataset file"));
  const fs::path typo = *dir_ / "pipline.yaml";
  WriteFile(typo, "dataset: " + Data().string() + "\npipline:\n  - {type: triangulate}\n");
  const CommandResult misspelt = RunCli("run --config " + typo.string());
  EXPECT_EQ(misspelt.exit_code, 2);
  EXPECT_THAT(misspelt.output, HasSubstr("unknown key 'pipline' — did you mean 'pipeline'?"));
}

// Class 8: an output that would replace an input.
TEST_F(CliReliabilityTest, OutputOverInputIsRefused) {
  const CommandResult run = RunCli(Run("--out " + dir_->string()));
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_THAT(run.output, HasSubstr("would replace"));
  EXPECT_TRUE(fs::exists(Data()));
  const fs::path sim = *dir_ / "sim.yaml";
  WriteFile(sim, "seed: 1\n");
  const CommandResult synth = RunCli("synth --config " + sim.string() + " --out " + sim.string());
  EXPECT_EQ(synth.exit_code, 2) << synth.output;
  EXPECT_THAT(synth.output, HasSubstr("would replace the simulation config"));
  EXPECT_EQ(ReadFile(sim), "seed: 1\n");
}

// Class 4: a run over an earlier one replaces the whole set or nothing.
TEST_F(CliReliabilityTest, ResultSetIsReplacedAsAWhole) {
  const fs::path out = *dir_ / "set";
  ASSERT_EQ(RunCli(Run("--out " + out.string())).exit_code, 0);
  WriteFile(out / "notes.txt", "mine\n");
  const std::string first = ReadFile(out / "config.resolved.yaml");
  // A failing run leaves the earlier set as it was.
  ASSERT_EQ(RunCli(Run("--out " + out.string() + " --set 'pipeline[0]={type: nope}'")).exit_code,
            2);
  EXPECT_EQ(ReadFile(out / "config.resolved.yaml"), first);
  const CommandResult second = RunCli(Run("--out " + out.string() + " --set 'frames={count: 2}'"));
  ASSERT_EQ(second.exit_code, 0) << second.output;
  EXPECT_THAT(ReadFile(out / "config.resolved.yaml"), HasSubstr("count: 2"));
  EXPECT_THAT(ReadFile(out / "metrics.json"), HasSubstr("\"frames\": 2"));
  EXPECT_EQ(ReadFile(out / "notes.txt"), "mine\n");  // not an output: kept
  const absl::StatusOr<Predictions> predictions = ReadPredictionsFile(out / "predictions.h5");
  ASSERT_TRUE(predictions.ok()) << predictions.status();
  EXPECT_EQ(predictions->num_frames(), 2);
  for (const auto& entry : fs::directory_iterator(*dir_)) {
    EXPECT_THAT(entry.path().filename().string(), Not(HasSubstr(".partial-")));
    EXPECT_THAT(entry.path().filename().string(), Not(HasSubstr(".old-")));
  }
}

// Class 1: a write that fails (here: past the file-size limit, as a full disk would) exits 2
// without a crash in HDF5's exit handler and leaves no temporary behind.
TEST_F(CliReliabilityTest, FailedWritesExitTwoAndLeaveNothingBehind) {
  const fs::path out = *dir_ / "limited";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);  // writes past the limit fail with EFBIG instead
    struct rlimit limit = {4 << 10, 4 << 10};
    setrlimit(RLIMIT_FSIZE, &limit);
    const std::string cli = ORPOSE_CLI_PATH;
    execl(cli.c_str(), cli.c_str(), "run", "--config", Config().c_str(), "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_FALSE(fs::exists(out));
  for (const auto& entry : fs::directory_iterator(*dir_)) {
    EXPECT_THAT(entry.path().filename().string(), Not(HasSubstr("limited.")));
  }
}

// Class 2: a grid size far below the bin size's useful range finishes at once.
TEST_F(CliReliabilityTest, PsmBoundsAreStatedOrFinishQuickly) {
  const CommandResult bins = RunCli(Run("--set 'pipeline[0]={type: psm, bins: 64}'"));
  EXPECT_EQ(bins.exit_code, 2);
  EXPECT_THAT(bins.output, HasSubstr("pipeline[0].bins: expected an integer in [2, 32]"));
  const CommandResult depth = RunCli(Run("--set 'fusion={type: orn_cross_view, "
                                         "depth_samples: 100000}'"));
  EXPECT_EQ(depth.exit_code, 2);
  EXPECT_THAT(depth.output, HasSubstr("fusion.depth_samples: expected an integer in [2, 2000]"));
  const CommandResult grid = RunCli(Run("--out " + (*dir_ / "grid").string() +
                                        " --set 'pipeline=[{type: triangulate}, "
                                        "{type: psm, grid_size_mm: 1}]'" +
                                        " --set 'frames={count: 1}'"));
  EXPECT_EQ(grid.exit_code, 0) << grid.output;
}

}  // namespace
}  // namespace orpose

namespace orpose {
namespace {

// Class 1: SIGTERM during a write leaves no temporary file behind.
TEST_F(CliReliabilityTest, TerminatedSynthLeavesNoTemporary) {
  const fs::path out = *dir_ / "killed.h5";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string cli = ORPOSE_CLI_PATH;
    const std::string config = std::string(ORPOSE_CONFIG_DIR) + "/sim/builtin.yaml";
    freopen("/dev/null", "w", stdout);
    execl(cli.c_str(), cli.c_str(), "synth", "--config", config.c_str(), "--out", out.c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const fs::path temporary = out.string() + ".tmp-" + std::to_string(child);
  for (int i = 0; i < 6000 && !fs::exists(temporary); ++i) usleep(10000);
  ASSERT_TRUE(fs::exists(temporary)) << "the writer never started";
  kill(child, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
  EXPECT_FALSE(fs::exists(temporary));
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace orpose
