#ifndef ORPOSE_EXPERIMENTS_RUN_OUTPUT_CHECK_H_
#define ORPOSE_EXPERIMENTS_RUN_OUTPUT_CHECK_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "nlohmann/json.hpp"

namespace orpose {

// The files every complete `orpose run` output directory holds.
inline constexpr const char* kRunOutputFiles[] = {"predictions.h5", "metrics.json", "metrics.md",
                                                  "solver_summary.json", "config.resolved.yaml"};

// OK when `dir` holds a complete output set of one run; else FailedPrecondition naming the
// directory and the first file missing. The readers of run outputs (merge, sweeps) call it,
// so a change to what "complete" means (e.g. a completion marker) is made here once.
absl::Status CheckCompleteRunOutput(const std::string& dir);
inline bool IsCompleteRunOutput(const std::string& dir) {
  return CheckCompleteRunOutput(dir).ok();
}

// A whole text file, and one parsed as JSON; errors name the file.
absl::StatusOr<std::string> ReadTextFile(const std::string& path);
absl::StatusOr<nlohmann::ordered_json> ReadJsonFile(const std::string& path);

}  // namespace orpose

#endif  // ORPOSE_EXPERIMENTS_RUN_OUTPUT_CHECK_H_
