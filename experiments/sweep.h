#ifndef ORPOSE_EXPERIMENTS_SWEEP_H_
#define ORPOSE_EXPERIMENTS_SWEEP_H_

#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace orpose {

// A sweep: the cross product of grids over each config, one run per point, and one
// comparison of all runs (sweep.md, sweep.csv in the sweep's directory).
struct SweepRequest {
  std::vector<std::string> configs;    // experiment configs
  std::vector<std::string> grids;      // "key.path=[v1, v2, ...]", values parsed as YAML
  std::vector<std::string> overrides;  // --set, applied to every run before the grid's
  std::string dataset_path;            // replaces every config's `dataset:` when set
  std::string output_dir;              // the sweep's directory
  int threads = -1;                    // per run (see ExperimentRequest::threads)
};

struct SweepRun {
  std::string config_path;
  std::vector<std::string> overrides;  // the request's, then one per grid
  std::string label;                   // "<config stem> key=value ...", for tables
  std::string output_dir;              // <sweep dir>/<config stem>/<grid point>
};

// The runs of a sweep in order: configs in the order given, the first grid varying slowest.
// Errors name the --grid flag that is malformed.
absl::StatusOr<std::vector<SweepRun>> ExpandSweep(const SweepRequest& request);

// OK when `run.output_dir` holds a complete output set whose config.resolved.yaml equals what
// the run would write now (same config, overrides and dataset): the sweep then skips it.
bool RunIsUpToDate(const SweepRun& run, const std::string& dataset_path);

// Runs every run that is not up to date, one after the other, each with request.threads
// workers, then writes the comparison. `progress` gets "run i/n" lines.
absl::Status RunSweep(const SweepRequest& request, std::ostream& progress);

// Reads the runs' metrics.json and solver_summary.json and writes sweep.md and sweep.csv
// (one row per run: the overrides, MPJPE per joint group, PA-MPJPE, PCKh@1/2, ms/frame,
// failed frames); every run must be complete.
absl::Status WriteSweepComparison(const std::string& output_dir,
                                  const std::vector<SweepRun>& runs);

}  // namespace orpose

#endif  // ORPOSE_EXPERIMENTS_SWEEP_H_
