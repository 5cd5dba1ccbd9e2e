#ifndef ORPOSE_EXPERIMENTS_SLURM_H_
#define ORPOSE_EXPERIMENTS_SLURM_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "experiments/experiment_config.h"
#include "experiments/sweep.h"

namespace orpose {

// What each Slurm array task asks for, and how the tasks are cut.
struct SlurmOptions {
  int shards = 1;             // shards per run, one array task each
  int cpus_per_task = 2;      // also the run's --threads
  std::string time = "1:00:00";  // --time of each task
  std::string memory;         // --mem of each task ("" = the cluster's default)
  std::string partition;      // "" = the cluster's default
  std::string orpose;         // the orpose executable the tasks run ("" = this one)
};

// Writes `<dir>/sweep.sbatch` (a job array: one task per (run, shard), logs in
// `<dir>/logs/task-<i>.out`; task 0 submits `<dir>/merge.sbatch` with afterok on the array)
// and `<dir>/merge.sbatch` (merges each run's shards, then writes the sweep's comparison by
// re-running `orpose sweep`, which skips the complete runs). `sbatch <dir>/sweep.sbatch` is
// the whole submission. Returns the path of sweep.sbatch; `dir` is `<sweep out>/slurm`.
absl::StatusOr<std::string> EmitSlurmSweep(const SweepRequest& request,
                                           const SlurmOptions& options);

// The same for one run (`orpose run --emit slurm --shards N`): `<output dir>.slurm/`.
absl::StatusOr<std::string> EmitSlurmRun(const ExperimentRequest& request,
                                         const SlurmOptions& options);

}  // namespace orpose

#endif  // ORPOSE_EXPERIMENTS_SLURM_H_
