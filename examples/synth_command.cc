// `orpose synth`: a benchmark dataset from motion capture (sim/synthesize.h).

#include <iostream>
#include <memory>

#include "examples/commands.h"
#include "gflags/gflags.h"
#include "sim/synthesize.h"

DEFINE_bool(dry_run, false,
            "synth: generate and evaluate the heatmaps (PCKh table) without writing a dataset");
DEFINE_int32(fit_detector, 0,
             "synth: run this many iterations of the calibration loop that fits the detector "
             "groups to the paper's SimpleNet PCKh row, print the fitted values; no dataset");

namespace orpose {

int RunSynthCommand(const CommandContext& context) {
  if (FLAGS_config.empty()) {
    return ReportError("synth", absl::InvalidArgumentError("--config is required"));
  }
  if (FLAGS_fit_detector < 0) {
    return ReportError("synth", absl::InvalidArgumentError("--fit_detector must be >= 0"));
  }
  if (FLAGS_fit_detector > 0) {
    auto simulation = sim::Simulation::Load(FLAGS_config, context.overrides);
    if (!simulation.ok()) return ReportError("synth", simulation.status());
    sim::FitDetectorToPaper(**simulation, FLAGS_fit_detector, std::cout);
    return kExitOk;
  }
  if (FLAGS_out.empty() && !FLAGS_dry_run) {
    return ReportError("synth",
                       absl::InvalidArgumentError("--out is required (or --dry_run to only "
                                                  "evaluate the simulated detector)"));
  }
  const absl::Status status = sim::Synthesize(FLAGS_config, context.overrides,
                                              FLAGS_dry_run ? "" : FLAGS_out, std::cout);
  if (!status.ok()) return ReportError("synth", status);
  return kExitOk;
}

}  // namespace orpose
