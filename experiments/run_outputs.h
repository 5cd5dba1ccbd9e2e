#ifndef ORPOSE_EXPERIMENTS_RUN_OUTPUTS_H_
#define ORPOSE_EXPERIMENTS_RUN_OUTPUTS_H_

#include <string>

#include "absl/status/status.h"
#include "core/skeleton.h"
#include "experiments/experiment.h"
#include "experiments/run_stages.h"

namespace orpose {

// The figures of every stage, each over the frames the last stage answered (the same set for
// all stages), and metrics.md's text.
ExperimentResult SummarizeRun(const ExperimentRequest& request, const ExperimentConfig& config,
                              const Skeleton& skeleton, const StageOutputs& outputs);

// Writes predictions.h5, metrics.json, metrics.md, solver_summary.json and
// config.resolved.yaml into config.output_dir as one set: all are written into
// "<dir>.partial-<pid>" beside it, which then replaces the directory by an atomic exchange, so
// the directory holds a complete earlier set or the complete new one, never a mix; on failure
// the earlier set is left as it was. Files of the earlier directory that are not outputs are
// kept. `frames_in_file` is
// the dataset's frame count (recorded in solver_summary.json).
absl::Status WriteRunOutputs(const ExperimentRequest& request, const ExperimentConfig& config,
                             const Skeleton& skeleton, const StageOutputs& outputs,
                             const ExperimentResult& result, int64_t frames_in_file);

}  // namespace orpose

#endif  // ORPOSE_EXPERIMENTS_RUN_OUTPUTS_H_
