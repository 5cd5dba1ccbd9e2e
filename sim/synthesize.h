#ifndef ORPOSE_SIM_SYNTHESIZE_H_
#define ORPOSE_SIM_SYNTHESIZE_H_

#include <ostream>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace orpose::sim {

// `orpose synth`: reads the simulation config (with "a.b=value" overrides), generates the
// dataset and writes it to `out_path` (atomically), printing a report (the measured PCKh
// table beside the paper's SimpleNet row) to `report`.
absl::Status Synthesize(const std::string& config_path, const std::vector<std::string>& overrides,
                        const std::string& out_path, std::ostream& report);

}  // namespace orpose::sim

#endif  // ORPOSE_SIM_SYNTHESIZE_H_
