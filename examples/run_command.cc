// `orpose run`: one experiment from its config.

#include <iostream>

#include "examples/commands.h"
#include "experiments/experiment.h"
#include "experiments/shards.h"
#include "experiments/slurm.h"

DEFINE_int32(threads, -1,
             "worker threads (0: every core); replaces the config's `threads:` (default 0)");
DEFINE_string(shard, "", "K/N: solve only the K-th of N slices of the frames into <out>.shard-K-of-N");
DEFINE_string(emit, "", "'slurm': write a Slurm job-array script (run, sweep) instead of running");
DEFINE_int32(shards, 1, "with --emit slurm: shards per run, one array task each");

namespace orpose {

int RunRunCommand(const CommandContext& context) {
  if (FLAGS_config.empty()) {
    return ReportError("run", absl::InvalidArgumentError("--config is required"));
  }
  if (!context.positional.empty()) {
    return ReportError("run", absl::InvalidArgumentError(
                                  "unexpected argument '" + context.positional.front() + "'"));
  }
  if (FLAGS_threads < -1 || FLAGS_threads > 1024) {
    return ReportError("run", absl::InvalidArgumentError(
                                  "--threads: expected 0 (every core) to 1024"));
  }
  ExperimentRequest request;
  request.config_path = FLAGS_config;
  request.overrides = context.overrides;
  request.dataset_path = FLAGS_data;
  request.output_dir = FLAGS_out;
  request.threads = FLAGS_threads;
  if (!FLAGS_shard.empty()) {
    const absl::Status status =
        ParseShard(FLAGS_shard, "--shard", &request.shard_index, &request.shard_count);
    if (!status.ok()) return ReportError("run", status);
  }
  if (FLAGS_emit == "slurm") {
    absl::StatusOr<std::string> script = EmitSlurmRun(request, SlurmOptionsFromFlags());
    if (!script.ok()) return ReportError("run", script.status());
    std::cout << "Submit with: sbatch " << *script << "\n";
    return kExitOk;
  }
  if (!FLAGS_emit.empty()) {
    return ReportError("run", absl::InvalidArgumentError("--emit: expected 'slurm', got '" +
                                                        FLAGS_emit + "'"));
  }
  absl::StatusOr<ExperimentResult> result = RunExperiment(request, std::cerr);
  if (!result.ok()) return ReportError("run", result.status());
  std::cout << result->metrics_markdown << "\nResults in " << result->output_dir << "/\n";
  return kExitOk;
}

}  // namespace orpose
