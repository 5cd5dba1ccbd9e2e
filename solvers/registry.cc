#include "solvers/registry.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "core/status_macros.h"
#include "solvers/ceres_refine_solver.h"
#include "solvers/psm_solver.h"
#include "solvers/sequence_refine_solver.h"
#include "solvers/triangulate_solver.h"

namespace orpose {

const std::vector<SolverRegistryEntry>& SolverRegistry() {
  static const std::vector<SolverRegistryEntry> kEntries = {
      {"triangulate", &CreateTriangulateSolver, nullptr},
      {"psm", &CreatePsmSolver, nullptr},
      {"orpsm", &CreateOrpsmSolver, nullptr},
      {"ceres_refine", &CreateCeresRefineSolver, nullptr},
      {"sequence_refine", nullptr, &CreateSequenceRefineSolver},
  };
  return kEntries;
}

std::vector<std::string> KnownSolverNames() {
  std::vector<std::string> names;
  for (const SolverRegistryEntry& entry : SolverRegistry()) names.push_back(entry.name);
  return names;
}

absl::StatusOr<SolverStage> CreateSolverStage(const ConfigNode& stage_config) {
  std::string type;
  ORPOSE_RETURN_IF_ERROR(stage_config.GetRequired("type", &type));
  for (const SolverRegistryEntry& entry : SolverRegistry()) {
    if (type != entry.name) continue;
    SolverStage stage;
    stage.type = type;
    if (entry.create_frame_solver != nullptr) {
      ORPOSE_ASSIGN_OR_RETURN(stage.frame_solver, entry.create_frame_solver(stage_config));
    } else {
      ORPOSE_ASSIGN_OR_RETURN(stage.sequence_solver, entry.create_sequence_solver(stage_config));
    }
    return stage;
  }
  return stage_config.Error("type", absl::StrCat("unknown solver '", type, "'; known: ",
                                                 absl::StrJoin(KnownSolverNames(), ", ")));
}

}  // namespace orpose
