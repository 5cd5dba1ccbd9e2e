#ifndef ORPOSE_SOLVERS_CERES_OPTIONS_H_
#define ORPOSE_SOLVERS_CERES_OPTIONS_H_

#include <functional>
#include <memory>
#include <string>
#include "absl/strings/string_view.h"
#include <vector>

#include "absl/status/status.h"
#include "ceres/loss_function.h"
#include "ceres/solver.h"
#include "io/config.h"
#include "solvers/pose_solver.h"

// Option reading shared by the Ceres solvers (ceres_refine, sequence_refine).

namespace orpose {

// A robust loss ρ applied to one term's squared residual s = ‖r‖², scaled by the term's
// weight: cost = ½ · weight · ρ(s). Ceres' definitions with a = scale:
//   none: ρ = s;  huber: ρ = s for s ≤ a², 2a√s − a² beyond;  cauchy: a² log(1 + s/a²);
//   soft_l1: 2a² (√(1 + s/a²) − 1).
struct LossOptions {
  enum class Type { kNone, kHuber, kCauchy, kSoftL1 };
  Type type = Type::kNone;
  double scale = 1.0;  // a, in the residual's unit (> 0); default 1
};

// One cost term's options, read from an optional mapping `<key>: {weight, <sigma_key>, loss,
// loss_scale}` of the stage (unknown keys rejected).
struct TermOptions {
  double weight = 1.0;  // multiplies the term's cost, >= 0; 0 drops the term; default 1
  double sigma = 1.0;   // the residual's scale, in the unit its key names (e.g. sigma_mm)
  LossOptions loss;
};
// `read_extra` (optional) reads a term's own further keys from the same mapping.
absl::Status ReadTermOptions(
    const ConfigNode& stage, absl::string_view key, absl::string_view sigma_key, TermOptions* term,
    const std::function<absl::Status(const ConfigNode&)>& read_extra = nullptr);

// Keeps the loss functions of one ceres::Problem built with
// loss_function_ownership = DO_NOT_TAKE_OWNERSHIP; must outlive the problem.
class LossPool {
 public:
  // ρ of `options` scaled by `weight` (ScaledLoss); nullptr (the plain square) for `none`
  // with weight 1.
  ceres::LossFunction* Get(const LossOptions& options, double weight);

 private:
  std::vector<std::unique_ptr<ceres::LossFunction>> losses_;
  // One unscaled ρ per (type, scale) seen, shared by the ScaledLoss wrappers.
  std::vector<std::pair<LossOptions, ceres::LossFunction*>> bases_;
};

// Reads the optional `ceres:` mapping of a stage into `options` (which holds the solver's
// defaults on entry):
//   linear_solver: DENSE_QR | DENSE_NORMAL_CHOLESKY | SPARSE_NORMAL_CHOLESKY | DENSE_SCHUR |
//                  SPARSE_SCHUR | ITERATIVE_SCHUR | CGNR
//   trust_region_strategy: LEVENBERG_MARQUARDT | DOGLEG
//   sparse_linear_algebra_library: SUITE_SPARSE | EIGEN_SPARSE | CX_SPARSE | NO_SPARSE
//   max_iterations (>= 0), max_solver_time_s (> 0), function_tolerance, gradient_tolerance,
//   parameter_tolerance (>= 0), num_threads (>= 1), progress_to_stdout (bool)
// then checks the result with ceres::Solver::Options::IsValid; every failure is an
// InvalidArgument naming the key path.
absl::Status ReadCeresSolverOptions(const ConfigNode& stage, ceres::Solver::Options* options);

// Iterations, initial and final cost, termination; `time_ms` measured by the caller.
SolveSummary ToSolveSummary(const ceres::Solver::Summary& summary, double time_ms);

}  // namespace orpose

#endif  // ORPOSE_SOLVERS_CERES_OPTIONS_H_
