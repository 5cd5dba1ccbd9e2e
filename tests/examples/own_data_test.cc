// The worked example of docs/own_data.md, run through the `orpose` command line: a simulated
// capture exported as OpenPose BODY_25 JSON per camera + an anipose calibration TOML, imported
// (no IMUs), run triangulate → ceres_refine, exported to TRC; plus the import checks that
// exit 2 naming the camera (rotations transposed, metres read as mm).

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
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
class OwnDataTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::MakeTempDir("own_data"));
    const std::string configs = ORPOSE_CONFIG_DIR;
    synth_ = new CommandResult(RunCli("synth --config " + configs + "/sim/builtin.yaml --out " +
                                      (*dir_ / "sim.h5").string()));
    exported_ = new CommandResult(RunCli("export --data " + (*dir_ / "sim.h5").string() +
                                         " --format openpose --out " + (*dir_ / "capture").string()));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete synth_;
    delete exported_;
  }
  static std::string Path(const std::string& name) { return (*dir_ / name).string(); }
  static std::string ImportArguments(const std::string& calib) {
    const std::string capture = Path("capture");
    return "import --calib " + calib + " --calib_format toml --keypoints " + capture +
           "/cam1 --keypoints " + capture + "/cam3," + capture + "/cam5 --keypoints " + capture +
           "/cam7 --keypoint_format openpose_body25 --skeleton totalcapture16 --ground_truth " +
           capture + "/ground_truth.csv --fps 15";
  }

  static fs::path* dir_;
  static CommandResult* synth_;
  static CommandResult* exported_;
};
fs::path* OwnDataTest::dir_ = nullptr;
CommandResult* OwnDataTest::synth_ = nullptr;
CommandResult* OwnDataTest::exported_ = nullptr;

TEST_F(OwnDataTest, ImportRunExport) {
  ASSERT_EQ(synth_->exit_code, 0) << synth_->output;
  ASSERT_EQ(exported_->exit_code, 0) << exported_->output;
  EXPECT_TRUE(fs::exists(Path("capture/cam1/cam1_000000000000_keypoints.json")));

  const CommandResult imported =
      RunCli(ImportArguments(Path("capture/calibration.toml")) + " --out " + Path("capture.h5"));
  ASSERT_EQ(imported.exit_code, 0) << imported.output;
  EXPECT_THAT(imported.output, HasSubstr("matched to cameras by name"));
  EXPECT_THAT(imported.output, HasSubstr("120 frames, 4 cameras, skeleton totalcapture16, no IMUs"));

  const CommandResult run = RunCli("run --config " + std::string(ORPOSE_CONFIG_DIR) +
                                   "/experiments/own_keypoints.yaml --data " +
                                   Path("capture.h5") + " --out " + Path("results"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const nlohmann::json metrics = nlohmann::json::parse(ReadFile(Path("results/metrics.json")));
  const double mpjpe = metrics["mpjpe_mm"]["Mean (All)"].get<double>();
  std::cout << "worked example: ceres_refine MPJPE " << mpjpe << " mm\n";
  EXPECT_GT(mpjpe, 1.0);
  EXPECT_LT(mpjpe, 30.0);

  // errors.csv: the header, 120 frames and a mean line per stage.
  std::istringstream errors(ReadFile(Path("results/errors.csv")));
  std::string header;
  std::getline(errors, header);
  EXPECT_THAT(header, HasSubstr("stage,row,dataset_frame,sequence,frame_in_sequence,mean_mm,root_mm"));
  int error_lines = 0, mean_lines = 0;
  for (std::string line; std::getline(errors, line); ++error_lines) {
    if (line.rfind("ceres_refine,mean,", 0) == 0) {
      ++mean_lines;
      EXPECT_NEAR(std::stod(line.substr(std::string("ceres_refine,mean,,,,").size())), mpjpe, 0.01);
    }
  }
  EXPECT_EQ(error_lines, 2 * 121);
  EXPECT_EQ(mean_lines, 1);

  const CommandResult trc =
      RunCli("export --run " + Path("results") + " --format trc --out " + Path("my.trc"));
  ASSERT_EQ(trc.exit_code, 0) << trc.output;
  std::istringstream lines(ReadFile(Path("my.trc")));
  std::string line;
  std::getline(lines, line);
  EXPECT_THAT(line, HasSubstr("PathFileType\t4\t(X/Y/Z)\tmy.trc"));
  std::getline(lines, line);
  std::getline(lines, line);
  EXPECT_EQ(line, "15.00\t15.00\t120\t16\tmm\t15.00\t1\t120");
  std::getline(lines, line);
  EXPECT_THAT(line, HasSubstr("Frame#\tTime\troot\t\t\trhip"));
  int rows = 0;
  while (std::getline(lines, line)) rows += !line.empty() && line[0] != '\t';
  EXPECT_EQ(rows, 120);

  if (std::system("/usr/bin/python3 -c 'import h5py, matplotlib, yaml' 2>/dev/null") == 0) {
    const CommandResult plot =
        RunCli("plot --plot_run " + Path("results") + " --plot_frame 10 --out " + Path("figures"));
    ASSERT_EQ(plot.exit_code, 0) << plot.output;
    for (const char* figure : {"errors_per_joint.png", "error_over_time.png", "skeleton_frame10.png"}) {
      EXPECT_GT(fs::file_size(Path("figures/") + figure), 10000u) << figure;
    }
    // The crops figure needs the orpose module beside the binary (a sanitizer build's module
    // does not load into the uninstrumented python: then the figure is skipped, saying so).
    const std::string python = fs::path(ORPOSE_CLI_PATH).parent_path().parent_path() / "python";
    if (std::system(("PYTHONPATH=" + python + " /usr/bin/python3 -c 'import orpose' 2>/dev/null")
                        .c_str()) == 0) {
      EXPECT_GT(fs::file_size(Path("figures/crops_frame10.png")), 10000u) << plot.output;
    } else {
      EXPECT_THAT(plot.output, HasSubstr("skipped")) << plot.output;
    }
  }

  const CommandResult bad_stage = RunCli("export --run " + Path("results") +
                                         " --format csv --stage psm --out " + Path("x.csv"));
  EXPECT_EQ(bad_stage.exit_code, 2);
  EXPECT_THAT(bad_stage.output, HasSubstr("'psm' is not a stage"));
}

TEST_F(OwnDataTest, TransposedRotationsExitTwoNamingTheCamera) {
  ASSERT_EQ(exported_->exit_code, 0) << exported_->output;
  // Rodrigues of Rᵀ is −r: negate every rotation vector.
  std::istringstream in(ReadFile(Path("capture/calibration.toml")));
  std::ofstream out(Path("transposed.toml"));
  for (std::string line; std::getline(in, line);) {
    double r[3];
    if (std::sscanf(line.c_str(), "rotation = [%lf, %lf, %lf]", &r[0], &r[1], &r[2]) == 3) {
      line = "rotation = [" + std::to_string(-r[0]) + ", " + std::to_string(-r[1]) + ", " +
             std::to_string(-r[2]) + "]";
    }
    out << line << "\n";
  }
  out.close();
  const CommandResult result =
      RunCli(ImportArguments(Path("transposed.toml")) + " --out " + Path("bad.h5"));
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("camera 'cam"));
  EXPECT_FALSE(fs::exists(Path("bad.h5")));
}

TEST_F(OwnDataTest, MetresReadAsMillimetresExitTwo) {
  ASSERT_EQ(exported_->exit_code, 0) << exported_->output;
  const CommandResult result = RunCli(ImportArguments(Path("capture/calibration.toml")) +
                                      " --units mm --out " + Path("bad_units.h5"));
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_THAT(result.output, HasSubstr("likely unit error"));
  EXPECT_FALSE(fs::exists(Path("bad_units.h5")));
}

}  // namespace
}  // namespace orpose
