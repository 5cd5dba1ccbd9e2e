#ifndef ORPOSE_EXPERIMENTS_EXPERIMENT_H_
#define ORPOSE_EXPERIMENTS_EXPERIMENT_H_

#include <array>
#include <ostream>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/metrics.h"
#include "experiments/experiment_config.h"

namespace orpose {

// The figures of one stage of a run (also written to metrics.json).
struct StageFigures {
  std::string name;       // the stage's type, e.g. "orpsm"
  GroupTable mpjpe_mm{};  // NaN when the dataset has no ground truth
  GroupTable pa_mpjpe_mm{};
  double time_ms_per_frame = 0.0;
  long failed_frames = 0;  // frames where the stage failed and the previous pose was kept
};
struct ExperimentResult {
  std::string output_dir;
  long frames = 0;
  std::vector<StageFigures> stages;         // in pipeline order
  std::array<GroupTable, 3> pckh{};         // of the heatmaps entering the solvers
  GroupTable outside_crop{};                // percent of PCKh's joints outside the crop
  double read_time_ms_per_frame = 0.0;      // reading and decompressing a frame
  double fusion_time_ms_per_frame = 0.0;
  double total_time_ms_per_frame = 0.0;     // read + fusion + every stage (CPU)
  int threads = 1;                          // worker threads of the run
  double wall_time_s = 0.0;                 // of the run (merged shards: their sum)
  std::string metrics_markdown;             // the content of metrics.md
};

// Reads the experiment config strictly (schema in README.md, "Experiment configs"), runs the
// 2D stage and the pipeline over the frames and writes predictions.h5, metrics.json,
// metrics.md, solver_summary.json and config.resolved.yaml into the output directory, each
// through a temporary file and a rename. `progress` gets a line now and then on long runs.
// With request.shard_count = N > 1 the run takes its slice of the frames (whole clips when
// the pipeline has a sequence stage) and writes into `<output dir>.shard-K-of-N` with a
// shard.json for `orpose merge` (experiments/shards.h).
absl::StatusOr<ExperimentResult> RunExperiment(const ExperimentRequest& request,
                                               std::ostream& progress);

}  // namespace orpose

#endif  // ORPOSE_EXPERIMENTS_EXPERIMENT_H_
