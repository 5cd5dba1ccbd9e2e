#ifndef ORPOSE_SIM_SYNTHESIZE_H_
#define ORPOSE_SIM_SYNTHESIZE_H_

#include <array>
#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "core/metrics.h"
#include "core/skeleton.h"
#include "sim/detector.h"
#include "sim/imu_model.h"

namespace orpose::sim {

// `orpose synth`: reads the simulation config (with "a.b=value" overrides), generates the
// dataset and writes it to `out_path` (atomically), printing a report (the measured PCKh
// table beside the paper's SimpleNet row) to `report`.
absl::Status Synthesize(const std::string& config_path, const std::vector<std::string>& overrides,
                        const std::string& out_path, std::ostream& report);

// The paper's SimpleNet PCKh rows on Total Capture (Table 1), per threshold (1/2, 1/6, 1/12),
// in the kGroupColumns layout, percent.
const std::array<GroupTable, 3>& PaperSimpleNetPckh();
// The paper's SimpleNet PCKh rows for what a simulation with skeleton preset `skeleton_name`
// stands for: Total Capture's (Table 1) for `totalcapture16`; none otherwise (the paper gives
// PCKh only on Total Capture; for Human3.6M, `h36m17`, it reports 3D errors only).
const std::array<GroupTable, 3>* PaperPckhFor(const std::string& skeleton_name);

// What a synthesis measured.
struct SynthesisSummary {
  int64_t frames = 0;
  int sequences = 0;
  std::array<GroupTable, 3> pckh{};               // percent, per threshold
  std::array<double, kNumGroups> occluded_share{};  // share of (view, joint) with degree > 0
  // Percent of the (view, joint) samples whose truth is in the image (those PCKh counts) that
  // lie outside the heatmap (core/metrics.h OutsideHeatmap).
  GroupTable outside_crop{};
  std::string skeleton_name;               // the preset: which paper row applies
  std::vector<std::string> imu_limb_names;
  std::vector<double> imu_mean_error_deg;  // per sensor, mean angle to the truth
  std::vector<double> imu_p95_error_deg;   // per sensor, 95th percentile of that angle
  std::string template_source;             // where bone_length_template_mm came from
};

// A loaded simulation (config parsed, motion loaded and mapped, rig built), reusable for
// several detector evaluations (the calibration loop).
class Simulation {
 public:
  static absl::StatusOr<std::unique_ptr<Simulation>> Load(
      const std::string& config_path, const std::vector<std::string>& overrides);
  virtual ~Simulation() = default;

  virtual const DetectorOptions& detector_options() const = 0;
  virtual int64_t num_frames() const = 0;
  // Generates everything; writes the dataset when `out_path` is not empty.
  virtual absl::StatusOr<SynthesisSummary> Run(const std::string& out_path) = 0;
  // Renders the heatmaps of every frame with `detector` and returns only the PCKh and the
  // occlusion shares (no IMU, no file): the calibration loop's evaluation.
  virtual SynthesisSummary EvaluateDetector(const DetectorOptions& detector) const = 0;

  virtual const Skeleton& skeleton() const = 0;
  virtual uint64_t seed() const = 0;
  virtual const ImuNoiseOptions& imu_options() const = 0;
  // imu.mode file: every test sequence with its recorded directions; empty otherwise.
  virtual std::vector<ImuSequenceData> RecordedImuSequences() const = 0;
};

// Prints the measured PCKh table beside the paper's row for the skeleton (and the
// differences), or alone with a sentence saying the paper has none; then the outside-crop
// and occlusion shares.
void PrintPckhReport(const SynthesisSummary& summary, std::ostream& out);
void PrintImuReport(const SynthesisSummary& summary, std::ostream& out);

// The calibration loop: adjusts each group's noise_visible_px (for @1/12), noise_occluded_px
// (for @1/6) and the wrong-peak probabilities (for @1/2) towards the paper's SimpleNet row,
// `iterations` times, printing each step; returns the fitted options (unchanged, with a
// sentence in `log`, when the paper has no row for the simulation's skeleton).
DetectorOptions FitDetectorToPaper(const Simulation& simulation, int iterations,
                                   std::ostream& log);

// Simulations of the noise model whose statistics stand for its expectation in the IMU fit
// and check.
inline constexpr int kImuFitRealizations = 16;

// `orpose synth --fit_imu N`: fits the noise model's per-sensor values to the recording of a
// config with imu.mode file (FitImuNoiseModel, N moment-matching rounds) and prints the
// recorded and fitted per-sensor mean and p95 errors.
absl::StatusOr<ImuNoiseOptions> FitImuToRecording(const Simulation& simulation, int iterations,
                                                  std::ostream& log);
// `orpose synth --check_imu model.yaml`: the same table for a given model against the
// recording of the config (e.g. another clip than the one it was fitted on).
absl::Status CheckImuModel(const Simulation& simulation, const ImuNoiseOptions& model,
                           std::ostream& log);
// A YAML file with one `imu:` mapping (mode noisy), as --fit_imu writes.
absl::StatusOr<ImuNoiseOptions> LoadImuModelFile(const Skeleton& skeleton,
                                                 const std::string& path);

}  // namespace orpose::sim

#endif  // ORPOSE_SIM_SYNTHESIZE_H_
