#include "solvers/ceres_options.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"

namespace orpose {
namespace {

absl::Status ReadLoss(const ConfigNode& node, LossOptions* loss) {
  std::string type = "none";
  ORPOSE_RETURN_IF_ERROR(node.GetEnum("loss", {"none", "huber", "cauchy", "soft_l1"}, &type));
  if (type == "huber") loss->type = LossOptions::Type::kHuber;
  if (type == "cauchy") loss->type = LossOptions::Type::kCauchy;
  if (type == "soft_l1") loss->type = LossOptions::Type::kSoftL1;
  if (type == "none") loss->type = LossOptions::Type::kNone;
  ORPOSE_RETURN_IF_ERROR(node.GetInRange("loss_scale", 1e-12, 1e12, &loss->scale));
  return absl::OkStatus();
}

}  // namespace

absl::Status ReadTermOptions(
    const ConfigNode& stage, absl::string_view key, absl::string_view sigma_key, TermOptions* term,
    const std::function<absl::Status(const ConfigNode&)>& read_extra) {
  if (!stage.Has(key)) return absl::OkStatus();
  ORPOSE_ASSIGN_OR_RETURN(const ConfigNode node, stage.Child(key));
  ORPOSE_RETURN_IF_ERROR(node.GetInRange("weight", 0.0, 1e12, &term->weight));
  ORPOSE_RETURN_IF_ERROR(node.GetInRange(sigma_key, 1e-12, 1e12, &term->sigma));
  ORPOSE_RETURN_IF_ERROR(ReadLoss(node, &term->loss));
  if (read_extra) ORPOSE_RETURN_IF_ERROR(read_extra(node));
  return node.CheckNoUnknownKeys();
}

ceres::LossFunction* LossPool::Get(const LossOptions& options, double weight) {
  if (options.type == LossOptions::Type::kNone && weight == 1.0) return nullptr;
  ceres::LossFunction* base = nullptr;
  if (options.type != LossOptions::Type::kNone) {
    for (const auto& [key, loss] : bases_) {
      if (key.type == options.type && key.scale == options.scale) base = loss;
    }
    if (base == nullptr) {
      switch (options.type) {
        case LossOptions::Type::kHuber:
          base = new ceres::HuberLoss(options.scale);
          break;
        case LossOptions::Type::kCauchy:
          base = new ceres::CauchyLoss(options.scale);
          break;
        case LossOptions::Type::kSoftL1:
          base = new ceres::SoftLOneLoss(options.scale);
          break;
        case LossOptions::Type::kNone:
          break;
      }
      losses_.emplace_back(base);
      bases_.emplace_back(options, base);
    }
    if (weight == 1.0) return base;
  }
  losses_.push_back(std::make_unique<ceres::ScaledLoss>(base, weight, ceres::DO_NOT_TAKE_OWNERSHIP));
  return losses_.back().get();
}

absl::Status ReadCeresSolverOptions(const ConfigNode& stage, ceres::Solver::Options* options) {
  if (stage.Has("ceres")) {
    ORPOSE_ASSIGN_OR_RETURN(const ConfigNode node, stage.Child("ceres"));
    std::string linear_solver = ceres::LinearSolverTypeToString(options->linear_solver_type);
    ORPOSE_RETURN_IF_ERROR(node.GetEnum("linear_solver",
                                        {"DENSE_QR", "DENSE_NORMAL_CHOLESKY",
                                         "SPARSE_NORMAL_CHOLESKY", "DENSE_SCHUR", "SPARSE_SCHUR",
                                         "ITERATIVE_SCHUR", "CGNR"},
                                        &linear_solver));
    ceres::StringToLinearSolverType(linear_solver, &options->linear_solver_type);

    std::string strategy =
        ceres::TrustRegionStrategyTypeToString(options->trust_region_strategy_type);
    ORPOSE_RETURN_IF_ERROR(
        node.GetEnum("trust_region_strategy", {"LEVENBERG_MARQUARDT", "DOGLEG"}, &strategy));
    ceres::StringToTrustRegionStrategyType(strategy, &options->trust_region_strategy_type);

    std::string sparse = ceres::SparseLinearAlgebraLibraryTypeToString(
        options->sparse_linear_algebra_library_type);
    ORPOSE_RETURN_IF_ERROR(node.GetEnum("sparse_linear_algebra_library",
                                        {"SUITE_SPARSE", "EIGEN_SPARSE", "CX_SPARSE", "NO_SPARSE"},
                                        &sparse));
    ceres::StringToSparseLinearAlgebraLibraryType(sparse,
                                                  &options->sparse_linear_algebra_library_type);

    ORPOSE_RETURN_IF_ERROR(node.GetInRange("max_iterations", 0, 1000000, &options->max_num_iterations));
    ORPOSE_RETURN_IF_ERROR(
        node.GetInRange("max_solver_time_s", 1e-6, 1e9, &options->max_solver_time_in_seconds));
    ORPOSE_RETURN_IF_ERROR(
        node.GetInRange("function_tolerance", 0.0, 1.0, &options->function_tolerance));
    ORPOSE_RETURN_IF_ERROR(
        node.GetInRange("gradient_tolerance", 0.0, 1.0, &options->gradient_tolerance));
    ORPOSE_RETURN_IF_ERROR(
        node.GetInRange("parameter_tolerance", 0.0, 1.0, &options->parameter_tolerance));
    ORPOSE_RETURN_IF_ERROR(node.GetInRange("num_threads", 1, 1024, &options->num_threads));
    ORPOSE_RETURN_IF_ERROR(
        node.Get("progress_to_stdout", &options->minimizer_progress_to_stdout));
    ORPOSE_RETURN_IF_ERROR(node.CheckNoUnknownKeys());
  }
  std::string error;
  if (!options->IsValid(&error)) {
    return stage.Error("ceres", absl::StrCat("Ceres rejects the solver options: ", error));
  }
  return absl::OkStatus();
}

SolveSummary ToSolveSummary(const ceres::Solver::Summary& summary, double time_ms) {
  SolveSummary result;
  result.time_ms = time_ms;
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.termination = ceres::TerminationTypeToString(summary.termination_type);
  return result;
}

}  // namespace orpose
