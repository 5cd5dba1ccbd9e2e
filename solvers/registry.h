#ifndef ORPOSE_SOLVERS_REGISTRY_H_
#define ORPOSE_SOLVERS_REGISTRY_H_

#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "io/config.h"
#include "solvers/pose_solver.h"

namespace orpose {

// One pipeline stage: exactly one of the two solvers is set.
struct SolverStage {
  std::string type;  // the registry name
  std::unique_ptr<PoseSolver> frame_solver;
  std::unique_ptr<SequenceSolver> sequence_solver;
};

// Factories read their options from the stage's mapping (its `type` key already read) and
// must reject unknown keys (ConfigNode::CheckNoUnknownKeys).
using FrameSolverFactory = absl::StatusOr<std::unique_ptr<PoseSolver>> (*)(const ConfigNode&);
using SequenceSolverFactory =
    absl::StatusOr<std::unique_ptr<SequenceSolver>> (*)(const ConfigNode&);

struct SolverRegistryEntry {
  const char* name;
  FrameSolverFactory create_frame_solver;        // null for a sequence solver
  SequenceSolverFactory create_sequence_solver;  // null for a frame solver
};

// The explicit table (solvers/registry.cc), in the order `orpose --help` lists them.
const std::vector<SolverRegistryEntry>& SolverRegistry();
std::vector<std::string> KnownSolverNames();

// Reads `type` and builds the stage; an unknown type is an error listing the known names.
absl::StatusOr<SolverStage> CreateSolverStage(const ConfigNode& stage_config);

}  // namespace orpose

#endif  // ORPOSE_SOLVERS_REGISTRY_H_
