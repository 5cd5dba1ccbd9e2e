// imu.mode: file — recorded IMU streams entering the simulator (.npy directions and Total
// Capture sensor files), the header recording the mode, and the noise-model fit.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include "Eigen/Geometry"
#include "absl/strings/str_replace.h"
#include "core/imu.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/config.h"
#include "io/dataset.h"
#include "io/imu_recording.h"
#include "sim/imu_model.h"
#include "sim/synthesize.h"
#include "tests/testing/files.h"
#include "yaml-cpp/yaml.h"

namespace orpose::sim {
namespace {

using ::testing::HasSubstr;

std::string BuiltinConfig() { return ConfigDir() + "/sim/builtin.yaml"; }

using orpose::testing::TempPath;

// The built-in clip cut short (1 s of walking at 30 Hz, every 2nd frame: 15 frames).
std::vector<std::string> ShortClip() {
  return {"motion.sources[0].walk_seconds=1", "motion.sources[0].reach_seconds=0",
          "motion.sources[0].crouch_seconds=0"};
}

std::vector<std::string> With(std::vector<std::string> overrides,
                              const std::vector<std::string>& more) {
  overrides.insert(overrides.end(), more.begin(), more.end());
  return overrides;
}

// Writes a float64 .npy [F, B, 3].
void WriteNpy(const std::string& path, const std::vector<ImuDirections>& frames) {
  const int64_t limbs = frames.empty() ? 0 : frames[0].cols();
  std::vector<double> values;  // a frame's 3 × B columns are its B rows of 3
  for (const ImuDirections& frame : frames) {
    values.insert(values.end(), frame.data(), frame.data() + 3 * limbs);
  }
  testing::WriteFile(path,
                     testing::NpyImage({static_cast<int64_t>(frames.size()), limbs, 3}, values));
}

struct Written {
  std::vector<Frame> frames;
  std::string generator_config;
};

Written Synthesized(const std::vector<std::string>& overrides, const std::string& name) {
  const std::string path = TempPath(name);
  std::ostringstream report;
  const absl::Status status = Synthesize(BuiltinConfig(), overrides, path, report);
  EXPECT_TRUE(status.ok()) << status;
  Written written;
  if (!status.ok()) return written;
  absl::StatusOr<std::unique_ptr<DatasetReader>> reader = DatasetReader::Open(path);
  EXPECT_TRUE(reader.ok()) << reader.status();
  written.generator_config = (*reader)->header().generator_config;
  for (int64_t f = 0; f < (*reader)->num_frames(); ++f) {
    absl::StatusOr<Frame> frame = (*reader)->ReadFrame(f);
    EXPECT_TRUE(frame.ok()) << frame.status();
    written.frames.push_back(*std::move(frame));
  }
  std::remove(path.c_str());
  return written;
}

std::string FileOverride(const std::string& path, const std::string& extra = "") {
  return "imu.files=[{sequence: builtin_walk_reach_crouch, format: npy, path: " + path + extra +
         "}]";
}

TEST(ImuFileTest, NpyWrittenFromADatasetRoundTrips) {
  const Written original = Synthesized(ShortClip(), "original.h5");
  ASSERT_EQ(original.frames.size(), 15u);
  std::vector<ImuDirections> directions;
  for (const Frame& frame : original.frames) directions.push_back(frame.imu_directions);
  directions[3].col(2).setConstant(NAN);  // a missing reading stays missing
  const std::string npy = TempPath("directions.npy");
  WriteNpy(npy, directions);
  const Written replayed =
      Synthesized(With(ShortClip(), {"imu.mode=file", FileOverride(npy, ", rows: generated")}),
                  "replayed.h5");
  ASSERT_EQ(replayed.frames.size(), directions.size());
  for (size_t f = 0; f < directions.size(); ++f) {
    for (int b = 0; b < directions[f].cols(); ++b) {
      if (f == 3 && b == 2) {
        EXPECT_TRUE(IsMissing(replayed.frames[f].imu_directions.col(b)));
        continue;
      }
      EXPECT_LT((replayed.frames[f].imu_directions.col(b) - directions[f].col(b)).norm(), 1e-12)
          << "frame " << f << " limb " << b;
    }
  }
  // The header says what made the directions, truthfully.
  const YAML::Node resolved = YAML::Load(replayed.generator_config);
  EXPECT_EQ(resolved["imu"]["mode"].as<std::string>(), "file");
  EXPECT_EQ(resolved["imu"]["files"][0]["path"].as<std::string>(), npy);
  EXPECT_EQ(resolved["imu"]["files"][0]["rows"].as<std::string>(), "generated");
  EXPECT_EQ(YAML::Load(original.generator_config)["imu"]["mode"].as<std::string>(), "noisy");
  std::remove(npy.c_str());
}

TEST(ImuFileTest, SourceRowsFollowTheClipsFrames) {
  // rows: source — row r is the clip's frame r: with subsample 2 and start_frame 4, generated
  // frame f takes row 4 + 2 f (+ row_offset 1).
  std::vector<ImuDirections> rows;
  for (int r = 0; r < 60; ++r) {
    ImuDirections frame(3, 8);
    for (int b = 0; b < 8; ++b) {
      const double angle = 0.01 * r + b;
      frame.col(b) = Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0);
    }
    rows.push_back(frame);
  }
  const std::string npy = TempPath("rows.npy");
  WriteNpy(npy, rows);
  const Written written = Synthesized(
      With(ShortClip(), {"motion.sources[0].start_frame=4", "imu.mode=file",
                         FileOverride(npy, ", row_offset: 1")}),
      "rows.h5");
  ASSERT_FALSE(written.frames.empty());
  for (size_t f = 0; f < written.frames.size(); ++f) {
    EXPECT_LT((written.frames[f].imu_directions - rows[4 + 2 * f + 1]).norm(), 1e-12) << f;
  }
  std::remove(npy.c_str());
}

TEST(ImuFileTest, BadRecordingsAreErrorsNamingTheFile) {
  const std::string npy = TempPath("short.npy");
  WriteNpy(npy, std::vector<ImuDirections>(5, ImuDirections::Constant(3, 8, 1.0 / std::sqrt(3.0))));
  const std::string wrong_shape = TempPath("wrong_shape.npy");
  WriteNpy(wrong_shape, std::vector<ImuDirections>(40, ImuDirections::Constant(3, 7, 0.0)));
  const std::string not_unit = TempPath("not_unit.npy");
  WriteNpy(not_unit, std::vector<ImuDirections>(40, ImuDirections::Constant(3, 8, 0.9)));
  struct Case {
    std::vector<std::string> overrides;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"imu.mode=file"}, "imu.files: mode: file needs a recording"},
      {{FileOverride(npy)}, "recordings are read only with mode: file"},
      {{"imu.mode=file", FileOverride(npy)}, "has 5 rows"},
      {{"imu.mode=file", FileOverride(wrong_shape)}, "shape: expected (F, 8, 3)"},
      {{"imu.mode=file", FileOverride(not_unit)}, "frame 0, limb 0: expected a unit direction"},
      {{"imu.mode=file", FileOverride(TempPath("absent.npy"))}, "no such file"},
      {{"imu.mode=file",
        "imu.files=[{sequence: walk, path: " + npy + "}]"},
       "no test source named 'walk'; the test sources: builtin_walk_reach_crouch"},
      {{"imu.mode=file", "imu.files=[{sequence: builtin_walk_reach_crouch, format: csv, path: " +
                             npy + "}]"},
       "imu.files[0].format"},
      {{"imu.sensors={rkne-rank: {white_noise_deg: 1}, knee: {white_noise_deg: 1}}"},
       "imu.sensors.knee: unknown IMU limb"},
  };
  for (const Case& c : cases) {
    std::ostringstream report;
    const absl::Status status =
        Synthesize(BuiltinConfig(), With(ShortClip(), c.overrides), "", report);
    EXPECT_FALSE(status.ok()) << c.message;
    EXPECT_THAT(std::string(status.message()), HasSubstr(c.message));
  }
  for (const std::string& path : {npy, wrong_shape, not_unit}) std::remove(path.c_str());
}

// A hand-made recording in Total Capture's layout (no real Total Capture file is available
// here): made from known directions with arbitrary calibrations, read back through them.
TEST(ImuFileTest, TotalCaptureSensorFilesGiveTheLimbDirections) {
  const Written truth = Synthesized(With(ShortClip(), {"imu.mode=ideal"}), "ideal.h5");
  ASSERT_EQ(truth.frames.size(), 15u);
  const std::vector<std::string> names = {"Head",    "Sternum",  "Pelvis",   "L_UpArm", "R_UpArm",
                                          "L_LowArm", "R_LowArm", "L_UpLeg", "R_UpLeg", "L_LowLeg",
                                          "R_LowLeg", "L_Foot",   "R_Foot"};
  // totalcapture16's IMU limbs in order: rhip-rkne, rkne-rank, lhip-lkne, lkne-lank,
  // lsho-lelb, lelb-lwri, rsho-relb, relb-rwri.
  const std::vector<std::string> limb_sensor = {"R_UpLeg",  "R_LowLeg", "L_UpLeg", "L_LowLeg",
                                                "L_UpArm",  "L_LowArm", "R_UpArm", "R_LowArm"};
  const Eigen::Vector3d axis = Eigen::Vector3d(0.0, -1.0, 0.0);  // the limb axis in the bone
  std::map<std::string, Eigen::Quaterniond> ref, bone;
  for (size_t s = 0; s < names.size(); ++s) {
    ref[names[s]] = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * s + 0.1, Eigen::Vector3d(1, 2, 3).normalized()));
    bone[names[s]] = Eigen::Quaterniond(Eigen::AngleAxisd(0.2 * s - 0.5, Eigen::Vector3d(-2, 1, 1).normalized()));
  }
  auto write_calibration = [&](const std::string& path,
                               const std::map<std::string, Eigen::Quaterniond>& table) {
    std::ofstream out(path);
    out.precision(12);
    out << names.size() << "\n";
    for (const std::string& name : names) {
      const Eigen::Quaterniond& q = table.at(name);
      out << name << "\t" << q.x() << " " << q.y() << " " << q.z() << " " << q.w() << "\n";
    }
  };
  const std::string sensors_path = TempPath("s1_walking1_Xsens.sensors");
  const std::string ref_path = TempPath("s1_walking1_calib_imu_ref.txt");
  const std::string bone_path = TempPath("s1_walking1_calib_imu_bone.txt");
  write_calibration(ref_path, ref);
  write_calibration(bone_path, bone);
  {
    std::ofstream out(sensors_path);
    out.precision(12);
    // rows: source — one row per frame of the 30 Hz clip (the dataset keeps every 2nd).
    const int num_rows = 2 * static_cast<int>(truth.frames.size());
    out << names.size() << "\t" << num_rows << "\n";
    for (int r = 0; r < num_rows; ++r) {
      out << r + 1 << "\n";
      const ImuDirections& d = truth.frames[r / 2].imu_directions;
      for (const std::string& name : names) {
        Eigen::Quaterniond world_from_bone = Eigen::Quaterniond::Identity();
        for (size_t b = 0; b < limb_sensor.size(); ++b) {
          if (limb_sensor[b] == name) {
            world_from_bone = Eigen::Quaterniond::FromTwoVectors(axis, d.col(b));
          }
        }
        // inertial_from_sensor = world_from_inertial⁻¹ · world_from_bone · bone_from_sensor.
        const Eigen::Quaterniond q = ref.at(name).conjugate() * world_from_bone * bone.at(name);
        out << name << "\t" << q.w() << "\t" << q.x() << "\t" << q.y() << "\t" << q.z()
            << "\t0.1\t-9.8\t0.2\n";
      }
    }
  }
  std::string sensors = "{";
  const std::vector<std::string> limbs = {"rhip-rkne", "rkne-rank", "lhip-lkne", "lkne-lank",
                                          "lsho-lelb", "lelb-lwri", "rsho-relb", "relb-rwri"};
  for (size_t b = 0; b < limbs.size(); ++b) {
    sensors += (b > 0 ? ", " : "") + limbs[b] + ": " + limb_sensor[b];
  }
  sensors += "}";
  const Written read = Synthesized(
      With(ShortClip(), {"imu.mode=file",
                         "imu.files=[{sequence: builtin_walk_reach_crouch, format: totalcapture, "
                         "path: " + sensors_path + ", calib_ref: " + ref_path +
                             ", calib_bone: " + bone_path + ", sensors: " + sensors +
                             ", limb_axis_in_bone: [0, -1, 0]}]"}),
      "totalcapture.h5");
  ASSERT_EQ(read.frames.size(), truth.frames.size());
  for (size_t f = 0; f < read.frames.size(); ++f) {
    EXPECT_LT((read.frames[f].imu_directions - truth.frames[f].imu_directions).norm(), 1e-9) << f;
  }
  EXPECT_EQ(YAML::Load(read.generator_config)["imu"]["files"][0]["format"].as<std::string>(),
            "totalcapture");
  // A sensor the file does not have.
  std::ostringstream report;
  const absl::Status missing = Synthesize(
      BuiltinConfig(),
      With(ShortClip(), {"imu.mode=file",
                         "imu.files=[{sequence: builtin_walk_reach_crouch, format: totalcapture, "
                         "path: " + sensors_path + ", calib_ref: " + ref_path +
                             ", calib_bone: " + bone_path + ", sensors: " +
                             absl::StrReplaceAll(sensors, {{"R_LowArm", "R_Hand"}}) + "}]"}),
      "", report);
  EXPECT_THAT(std::string(missing.message()), HasSubstr("no sensor 'R_Hand'"));
  for (const std::string& path : {sensors_path, ref_path, bone_path}) std::remove(path.c_str());
}

}  // namespace
}  // namespace orpose::sim
