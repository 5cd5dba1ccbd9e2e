#ifndef ORPOSE_IO_PREDICTIONS_H_
#define ORPOSE_IO_PREDICTIONS_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/frame.h"

namespace orpose {

// The per-frame predictions of a run, in memory (docs/dataset_format.md gives the HDF5
// layout). Entries never set are NaN (joints, confidence, ground truth) or -1 (frame index).
struct Predictions {
  std::string dataset_path;  // the dataset the run read; may be empty
  std::vector<std::string> joint_names;
  std::vector<std::string> stage_names;                  // pipeline stages, in order
  std::vector<int64_t> frame_index;                      // per row: the frame's row in the dataset
  std::vector<FrameInfo> frame_info;                     // per row
  std::vector<std::vector<Eigen::Matrix3Xd>> joints_mm;  // [stage][row]: 3 × J, mm, world
  std::vector<std::vector<Eigen::VectorXd>> confidence;  // [stage][row]: J
  std::optional<std::vector<Eigen::Matrix3Xd>> ground_truth_mm;  // [row]: 3 × J, mm

  int64_t num_frames() const { return static_cast<int64_t>(frame_index.size()); }
};

// Collects a run's predictions in memory (they are small: S × F × J × 4 doubles) and writes
// them at Close() to `<path>.tmp-<pid>`, renamed to `path`; nothing is on disk before.
class PredictionsWriter {
 public:
  // Errors: empty or duplicate joint names, empty stage names, num_frames < 0.
  static absl::StatusOr<std::unique_ptr<PredictionsWriter>> Create(
      const std::string& path, const std::vector<std::string>& joint_names,
      const std::vector<std::string>& stage_names, int64_t num_frames);

  PredictionsWriter(const PredictionsWriter&) = delete;
  PredictionsWriter& operator=(const PredictionsWriter&) = delete;

  // Recorded as the root attribute `dataset`.
  void set_dataset_path(const std::string& dataset_path) {
    predictions_.dataset_path = dataset_path;
  }
  // Where row `row` comes from: its row in the dataset and its labels.
  absl::Status SetFrame(int64_t row, int64_t dataset_frame, const FrameInfo& info);
  // The result of stage `stage` on row `row`: joints 3 × J (mm, world), confidence J.
  // Non-finite joints are allowed (a failed stage writes NaN).
  absl::Status Set(int64_t row, int stage, const Eigen::Matrix3Xd& joints_mm,
                   const Eigen::VectorXd& confidence);
  // Ground truth of row `row` (3 × J, mm). The file holds /ground_truth_mm when any row was
  // set; rows never set are NaN.
  absl::Status SetGroundTruth(int64_t row, const Eigen::Matrix3Xd& joints_mm);
  // Writes the file; a second call fails.
  absl::Status Close();

  const Predictions& predictions() const { return predictions_; }

 private:
  PredictionsWriter(std::string path, Predictions predictions)
      : path_(std::move(path)), predictions_(std::move(predictions)) {}
  absl::Status CheckRow(int64_t row) const;

  std::string path_;
  Predictions predictions_;
  bool closed_ = false;
};

// Reads a whole predictions file (written by PredictionsWriter); errors name the file and
// the HDF5 field.
absl::StatusOr<Predictions> ReadPredictionsFile(const std::string& path);

// The format version PredictionsWriter writes (root attribute `format_version`).
inline constexpr int kPredictionsFormatVersion = 1;

}  // namespace orpose

#endif  // ORPOSE_IO_PREDICTIONS_H_
