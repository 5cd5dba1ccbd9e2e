// Writes a dataset and a predictions file with the C++ writers and has
// tests/python/check_dataset_format.py (Debian's /usr/bin/python3 + h5py) check them against
// the layout docs/dataset_format.md documents. Skipped when python3 or h5py is absent.

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "gtest/gtest.h"
#include "io/dataset.h"
#include "io/predictions.h"
#include "tests/testing/files.h"

namespace orpose {
namespace {

constexpr char kPython[] = "/usr/bin/python3";
constexpr int kFrames = 4, kViews = 2, kJoints = 3, kLimbs = 2, kHeight = 4, kWidth = 5;

// The values below are repeated in check_dataset_format.py (pattern_*): keep both in step.
DatasetHeader PatternHeader() {
  DatasetHeader header;
  header.skeleton_name = "pattern3";
  header.joint_names = {"root", "hip", "knee"};
  header.imu_limb_names = {"root-hip", "hip-knee"};
  header.heatmap_height = kHeight;
  header.heatmap_width = kWidth;
  header.has_ground_truth = true;
  header.bone_length_template_mm = std::vector<double>{100.0, 200.0};
  header.generator_config = "pattern: true\n";
  header.rigs = SingleRig({});
  for (int v = 0; v < kViews; ++v) {
    Camera camera;
    camera.name = absl::StrCat("cam", v);
    if (v == 1) camera.cam_from_world << 0, 1, 0, -1, 0, 0, 0, 0, 1;
    camera.center_in_world = Eigen::Vector3d(100.0 * v, -50.0, -2000.0);
    camera.fx = 1000.0 + v;
    camera.fy = 1001.0 + v;
    camera.cx = 500.0;
    camera.cy = 400.0;
    camera.width = 1000;
    camera.height = 800 + v;
    camera.distortion = v == 0 ? Distortion::kOpenCv : Distortion::kH36m;
    camera.k1 = 0.01 * (v + 1);
    camera.k2 = 0.02;
    camera.k3 = 0.03;
    camera.p1 = 0.004;
    camera.p2 = 0.005;
    header.rigs[0].cameras.push_back(camera);
  }
  return header;
}

Eigen::Vector3d PatternGroundTruth(int f, int j) {
  return Eigen::Vector3d(100.0 * j, 50.0 * f, 3000.0 + 10.0 * j);
}

Frame PatternFrame(int f) {
  Frame frame;
  frame.info = {absl::StrCat("seq", f / 2), "S1", f < 2 ? "walk" : "run", f % 2};
  frame.heatmaps = HeatmapStack(kViews, kJoints, kHeight, kWidth);
  for (int v = 0; v < kViews; ++v) {
    for (int j = 0; j < kJoints; ++j) {
      for (int y = 0; y < kHeight; ++y) {
        for (int x = 0; x < kWidth; ++x) {
          frame.heatmaps.at(v, j, y, x) =
              static_cast<float>(((f * 7 + v * 5 + j * 3 + y * 2 + x) % 97) / 97.0);
        }
      }
    }
    Affine2d affine;
    affine << 1.0 + f, 0.5, 10.0 * v, 0.25, 2.0 + v, -3.0;
    frame.heatmaps.set_heatmap_from_image(v, affine);
  }
  frame.imu_directions.resize(3, kLimbs);
  for (int b = 0; b < kLimbs; ++b) {
    if ((f + b) % 2 == 0) {
      frame.imu_directions.col(b).setConstant(std::numeric_limits<double>::quiet_NaN());
    } else {
      frame.imu_directions.col(b) = Eigen::Vector3d::Unit(b % 3);
    }
  }
  Eigen::Matrix3Xd truth(3, kJoints);
  for (int j = 0; j < kJoints; ++j) truth.col(j) = PatternGroundTruth(f, j);
  frame.ground_truth = truth;
  return frame;
}

bool PythonHasH5py() {
  if (access(kPython, X_OK) != 0) return false;
  const std::string command = absl::StrCat(kPython, " -c 'import h5py, numpy' > /dev/null 2>&1");
  return std::system(command.c_str()) == 0;
}

TEST(DatasetPythonTest, H5pyReadsTheDocumentedLayout) {
  if (!PythonHasH5py()) {
    GTEST_SKIP() << kPython << " with h5py and numpy not found (Debian: apt-get install "
                 << "python3-h5py); the layout check is skipped";
  }
  const std::filesystem::path script = std::filesystem::path(__FILE__).parent_path().parent_path() /
                                       "python" / "check_dataset_format.py";
  ASSERT_TRUE(std::filesystem::exists(script)) << script;
  const std::filesystem::path dir = testing::MakeTempDir("dataset_python");
  const std::string dataset_path = (dir / "pattern.h5").string();
  const std::string predictions_path = (dir / "predictions.h5").string();

  const DatasetHeader header = PatternHeader();
  {
    auto writer = DatasetWriter::Create(dataset_path, header);
    ASSERT_TRUE(writer.ok()) << writer.status();
    for (int f = 0; f < kFrames; ++f) ASSERT_TRUE((*writer)->Append(PatternFrame(f)).ok());
    ASSERT_TRUE((*writer)->Close().ok());
  }
  {
    auto writer = PredictionsWriter::Create(predictions_path, header.joint_names,
                                            {"triangulate", "orpsm"}, kFrames);
    ASSERT_TRUE(writer.ok()) << writer.status();
    (*writer)->set_dataset_path("pattern.h5");
    for (int f = 0; f < kFrames; ++f) {
      ASSERT_TRUE((*writer)->SetFrame(f, 10 + f, PatternFrame(f).info).ok());
      ASSERT_TRUE((*writer)->SetGroundTruth(f, *PatternFrame(f).ground_truth).ok());
      for (int s = 0; s < 2; ++s) {
        if (s == 1 && f == 0) continue;  // left unset: NaN in the file
        Eigen::Matrix3Xd joints(3, kJoints);
        Eigen::VectorXd confidence(kJoints);
        for (int j = 0; j < kJoints; ++j) {
          joints.col(j) = Eigen::Vector3d(1000.0 * s + f, j, -j);
          confidence[j] = 0.5 * s + 0.01 * j;
        }
        ASSERT_TRUE((*writer)->Set(f, s, joints, confidence).ok());
      }
    }
    ASSERT_TRUE((*writer)->Close().ok());
  }

  // The documented camera model must reproduce orpose's projections.
  std::string projections;
  for (int v = 0; v < kViews; ++v) {
    for (int j = 0; j < kJoints; ++j) {
      const std::optional<Eigen::Vector2d> pixel =
          header.rigs[0].cameras[v].Project(PatternGroundTruth(2, j));
      ASSERT_TRUE(pixel.has_value());
      projections +=
          absl::StrFormat(" --projection %d,2,%d,%.12f,%.12f", v, j, pixel->x(), pixel->y());
    }
  }
  const std::string command =
      absl::StrCat(kPython, " ", script.string(), " --pattern --dataset ", dataset_path,
                   " --predictions ", predictions_path, projections, " 2>&1");
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  char buffer[4096];
  while (fgets(buffer, sizeof(buffer), pipe) != nullptr) output += buffer;
  const int status = pclose(pipe);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << command << "\n" << output;
  EXPECT_NE(output.find("all checks passed"), std::string::npos) << output;
  // ORPOSE_KEEP_TEST_FILES=1 keeps the two files for inspection.
  if (std::getenv("ORPOSE_KEEP_TEST_FILES") == nullptr) std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace orpose
