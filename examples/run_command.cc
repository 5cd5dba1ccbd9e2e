// `orpose run`: one experiment from its config.

#include <iostream>

#include "examples/commands.h"
#include "experiments/experiment.h"

namespace orpose {

int RunRunCommand(const CommandContext& context) {
  if (FLAGS_config.empty()) {
    return ReportError("run", absl::InvalidArgumentError("--config is required"));
  }
  if (!context.positional.empty()) {
    return ReportError("run", absl::InvalidArgumentError(
                                  "unexpected argument '" + context.positional.front() + "'"));
  }
  ExperimentRequest request;
  request.config_path = FLAGS_config;
  request.overrides = context.overrides;
  request.dataset_path = FLAGS_data;
  request.output_dir = FLAGS_out;
  absl::StatusOr<ExperimentResult> result = RunExperiment(request, std::cerr);
  if (!result.ok()) return ReportError("run", result.status());
  std::cout << result->metrics_markdown << "\nResults in " << result->output_dir << "/\n";
  return kExitOk;
}

}  // namespace orpose
