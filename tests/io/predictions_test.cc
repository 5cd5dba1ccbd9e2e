#include "io/predictions.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/files.h"

namespace orpose {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::TempPath;

const std::vector<std::string> kJointNames = {"root", "hip", "knee"};
const std::vector<std::string> kStages = {"triangulate", "orpsm", "triangulate"};
constexpr int kFrames = 5;

Eigen::Matrix3Xd RandomPose(std::mt19937_64* random) {
  std::uniform_real_distribution<double> uniform(-1000.0, 1000.0);
  Eigen::Matrix3Xd pose(3, kJointNames.size());
  for (int j = 0; j < pose.cols(); ++j) {
    pose.col(j) = Eigen::Vector3d(uniform(*random), uniform(*random), uniform(*random));
  }
  return pose;
}

TEST(PredictionsTest, RoundTrip) {
  const std::string path = TempPath("round_trip.h5");
  auto writer = PredictionsWriter::Create(path, kJointNames, kStages, kFrames);
  ASSERT_TRUE(writer.ok()) << writer.status();
  (*writer)->set_dataset_path("data/x.h5");
  std::mt19937_64 random(3);
  std::vector<std::vector<Eigen::Matrix3Xd>> poses(kStages.size());
  std::vector<Eigen::Matrix3Xd> truth;
  for (int f = 0; f < kFrames; ++f) {
    ASSERT_TRUE(
        (*writer)
            ->SetFrame(f, 100 + f, {f < 2 ? "seq_a" : "seq_b", "s1", f < 2 ? "walk" : "run", 7 + f})
            .ok());
    for (int s = 0; s < static_cast<int>(kStages.size()); ++s) {
      poses[s].push_back(RandomPose(&random));
      if (s == 1 && f == 3) continue;  // never set: stays NaN
      const Eigen::VectorXd confidence = Eigen::VectorXd::Constant(kJointNames.size(), 0.1 * s + f);
      ASSERT_TRUE((*writer)->Set(f, s, poses[s].back(), confidence).ok());
    }
    truth.push_back(RandomPose(&random));
    ASSERT_TRUE((*writer)->SetGroundTruth(f, truth.back()).ok());
  }
  EXPECT_FALSE(std::filesystem::exists(path)) << "the file appears only at Close()";
  ASSERT_TRUE((*writer)->Close().ok());
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp-" + std::to_string(getpid())));

  auto read = ReadPredictionsFile(path);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->dataset_path, "data/x.h5");
  EXPECT_EQ(read->joint_names, kJointNames);
  EXPECT_EQ(read->stage_names, kStages);
  ASSERT_EQ(read->num_frames(), kFrames);
  ASSERT_TRUE(read->ground_truth_mm.has_value());
  for (int f = 0; f < kFrames; ++f) {
    EXPECT_EQ(read->frame_index[f], 100 + f);
    EXPECT_EQ(read->frame_info[f].sequence, f < 2 ? "seq_a" : "seq_b");
    EXPECT_EQ(read->frame_info[f].subject, "s1");
    EXPECT_EQ(read->frame_info[f].action, f < 2 ? "walk" : "run");
    EXPECT_EQ(read->frame_info[f].frame_in_sequence, 7 + f);
    EXPECT_EQ((*read->ground_truth_mm)[f], truth[f]);
    for (int s = 0; s < static_cast<int>(kStages.size()); ++s) {
      if (s == 1 && f == 3) {
        EXPECT_TRUE(read->joints_mm[s][f].array().isNaN().all());
        EXPECT_TRUE(read->confidence[s][f].array().isNaN().all());
        continue;
      }
      EXPECT_EQ(read->joints_mm[s][f], poses[s][f]) << "stage " << s << " frame " << f;
      EXPECT_EQ(read->confidence[s][f], Eigen::VectorXd::Constant(kJointNames.size(), 0.1 * s + f));
    }
  }
  std::filesystem::remove(path);
}

TEST(PredictionsTest, NoGroundTruthAndUnsetFrames) {
  const std::string path = TempPath("sparse.h5");
  auto writer = PredictionsWriter::Create(path, kJointNames, {"triangulate"}, 2);
  ASSERT_TRUE(writer.ok()) << writer.status();
  ASSERT_TRUE((*writer)->Close().ok());
  auto read = ReadPredictionsFile(path);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_FALSE(read->ground_truth_mm.has_value());
  EXPECT_EQ(read->frame_index, (std::vector<int64_t>{-1, -1}));
  EXPECT_EQ(read->frame_info[1].sequence, "");
  EXPECT_TRUE(read->joints_mm[0][1].array().isNaN().all());
  std::filesystem::remove(path);
}

TEST(PredictionsTest, RejectsBadCalls) {
  const std::string path = TempPath("bad.h5");
  EXPECT_THAT(PredictionsWriter::Create(path, {"a", "a"}, kStages, 1).status().message(),
              AllOf(HasSubstr(path), HasSubstr("/joint_names")));
  EXPECT_FALSE(PredictionsWriter::Create(path, kJointNames, {""}, 1).ok());
  EXPECT_FALSE(PredictionsWriter::Create(path, kJointNames, kStages, -1).ok());
  auto writer = PredictionsWriter::Create(path, kJointNames, kStages, 2);
  ASSERT_TRUE(writer.ok());
  const Eigen::Matrix3Xd pose = Eigen::Matrix3Xd::Zero(3, kJointNames.size());
  const Eigen::VectorXd confidence = Eigen::VectorXd::Ones(kJointNames.size());
  EXPECT_EQ((*writer)->Set(2, 0, pose, confidence).code(), absl::StatusCode::kOutOfRange);
  EXPECT_EQ((*writer)->Set(0, 3, pose, confidence).code(), absl::StatusCode::kOutOfRange);
  EXPECT_THAT((*writer)->Set(0, 0, Eigen::Matrix3Xd::Zero(3, 2), confidence).message(),
              HasSubstr("/joints_mm"));
  EXPECT_THAT((*writer)->SetGroundTruth(0, Eigen::Matrix3Xd::Zero(3, 4)).message(),
              HasSubstr("/ground_truth_mm"));
  ASSERT_TRUE((*writer)->Close().ok());
  EXPECT_EQ((*writer)->Close().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ((*writer)->Set(0, 0, pose, confidence).code(), absl::StatusCode::kFailedPrecondition);

  EXPECT_THAT(PredictionsWriter::Create("/nonexistent-dir/p.h5", kJointNames, kStages, 1)
                  .status()
                  .message(),
              HasSubstr("/nonexistent-dir/p.h5"));
  std::filesystem::remove(path);
}

// Rows stream out a block at a time; a reader reads any slice of them.
TEST(PredictionsTest, ManyRowsStreamedAndReadInSlices) {
  const std::string path = TempPath("many.h5");
  const int64_t frames = 2 * kPredictionsBlockRows + 7;
  auto writer = PredictionsWriter::Create(path, kJointNames, kStages, frames);
  ASSERT_TRUE(writer.ok()) << writer.status();
  std::mt19937_64 random(5);
  std::vector<Eigen::Matrix3Xd> poses, truth;
  for (int64_t f = 0; f < frames; ++f) {
    if (f % 100 == 3) {
      poses.push_back(Eigen::Matrix3Xd::Constant(3, kJointNames.size(), NAN));
      truth.push_back(poses.back());
      continue;  // skipped: written unset
    }
    ASSERT_TRUE((*writer)->SetFrame(f, 2 * f, {absl::StrCat("seq", f / 300), "s", "a", f}).ok());
    poses.push_back(RandomPose(&random));
    truth.push_back(RandomPose(&random));
    const Eigen::VectorXd confidence = Eigen::VectorXd::Constant(kJointNames.size(), f);
    ASSERT_TRUE((*writer)->Set(f, 2, poses.back(), confidence).ok());
    if (f >= 10) ASSERT_TRUE((*writer)->SetGroundTruth(f, truth.back()).ok());
  }
  EXPECT_EQ((*writer)->SetFrame(5, 0, {}).code(), absl::StatusCode::kFailedPrecondition)
      << "rows are written in order";
  ASSERT_TRUE((*writer)->Close().ok());

  auto whole = ReadPredictionsFile(path);
  ASSERT_TRUE(whole.ok()) << whole.status();
  ASSERT_EQ(whole->num_frames(), frames);
  auto reader = PredictionsReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  EXPECT_EQ((*reader)->num_frames(), frames);
  EXPECT_TRUE((*reader)->has_ground_truth());
  const int64_t begin = kPredictionsBlockRows - 5, count = 300;
  auto slice = (*reader)->Read(begin, count);
  ASSERT_TRUE(slice.ok()) << slice.status();
  ASSERT_EQ(slice->num_frames(), count);
  for (int64_t i = 0; i < count; ++i) {
    const int64_t f = begin + i;
    const bool skipped = f % 100 == 3;
    EXPECT_EQ(slice->frame_index[i], skipped ? -1 : 2 * f);
    EXPECT_EQ(whole->frame_index[f], slice->frame_index[i]);
    EXPECT_EQ(slice->frame_info[i].sequence, skipped ? "" : absl::StrCat("seq", f / 300));
    EXPECT_TRUE(slice->joints_mm[0][i].array().isNaN().all());
    if (skipped) {
      EXPECT_TRUE(slice->joints_mm[2][i].array().isNaN().all());
      EXPECT_TRUE((*slice->ground_truth_mm)[i].array().isNaN().all());
    } else {
      EXPECT_EQ(slice->joints_mm[2][i], poses[f]) << f;
      EXPECT_EQ(slice->confidence[2][i][0], f);
      EXPECT_EQ((*slice->ground_truth_mm)[i], truth[f]) << f;
    }
  }
  EXPECT_TRUE((*whole->ground_truth_mm)[9].array().isNaN().all()) << "set from row 10 on";
  EXPECT_EQ((*reader)->Read(frames - 1, 2).status().code(), absl::StatusCode::kOutOfRange);
  std::filesystem::remove(path);
}

// A writer destroyed before Close() leaves nothing behind.
TEST(PredictionsTest, UnclosedWriterRemovesItsTemporary) {
  const std::string path = TempPath("unclosed.h5");
  {
    auto writer = PredictionsWriter::Create(path, kJointNames, kStages, 3);
    ASSERT_TRUE(writer.ok());
    ASSERT_TRUE((*writer)->SetFrame(0, 0, {}).ok());
    EXPECT_TRUE(std::filesystem::exists(path + ".tmp-" + std::to_string(getpid())));
  }
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp-" + std::to_string(getpid())));
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST(PredictionsTest, ReaderErrorsNameTheFile) {
  const std::string missing = TempPath("missing.h5");
  EXPECT_EQ(ReadPredictionsFile(missing).status().code(), absl::StatusCode::kNotFound);
  const std::string text = TempPath("text.h5");
  std::ofstream(text) << "not hdf5";
  EXPECT_THAT(ReadPredictionsFile(text).status().message(), HasSubstr(text));

  const std::string whole = TempPath("whole.h5");
  auto writer = PredictionsWriter::Create(whole, kJointNames, kStages, 50);
  ASSERT_TRUE(writer.ok());
  ASSERT_TRUE((*writer)->Close().ok());
  const std::string truncated = TempPath("truncated.h5");
  std::filesystem::copy_file(whole, truncated, std::filesystem::copy_options::overwrite_existing);
  std::filesystem::resize_file(truncated, std::filesystem::file_size(whole) / 2);
  const absl::Status status = ReadPredictionsFile(truncated).status();
  EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(status.message(), HasSubstr(truncated));
  for (const std::string& path : {text, whole, truncated}) std::filesystem::remove(path);
}

}  // namespace
}  // namespace orpose
