#include "experiments/experiment.h"

#include <vector>

#include "absl/strings/str_cat.h"
#include "core/status_macros.h"
#include "experiments/experiment_config.h"
#include "experiments/run_outputs.h"
#include "experiments/run_stages.h"
#include "io/config.h"
#include "io/dataset.h"
#include "io/skeleton_io.h"

namespace orpose {
namespace {

// The limb-length template the solvers and the fusion share: the dataset's, or a file's.
absl::StatusOr<std::vector<double>> ReadBoneLengths(const ExperimentRequest& request,
                                                    const ExperimentConfig& config,
                                                    const DatasetHeader& header,
                                                    const Skeleton& skeleton) {
  if (config.bone_lengths != "dataset") {
    return LoadBoneLengthsFile(skeleton, config.bone_lengths);
  }
  if (!header.bone_length_template_mm.has_value()) {
    ORPOSE_ASSIGN_OR_RETURN(const ConfigNode root,
                            ConfigNode::FromYaml(config.document, request.config_path, ""));
    return root.Error("bone_lengths", absl::StrCat("the dataset ", config.dataset_path,
                                                   " has no bone-length template; give a "
                                                   "bone-lengths file"));
  }
  return *header.bone_length_template_mm;
}

// The dataset rows the config selects (frames.start, count, step).
absl::StatusOr<std::vector<int64_t>> SelectRows(const ExperimentRequest& request,
                                                const ExperimentConfig& config,
                                                int64_t available) {
  if (config.frame_start >= available) {
    return absl::OutOfRangeError(absl::StrCat(request.config_path, ": frames.start: ",
                                              config.frame_start, " but the dataset ",
                                              config.dataset_path, " has ", available,
                                              " frames"));
  }
  std::vector<int64_t> rows;
  for (int64_t row = config.frame_start;
       row < available && (config.frame_count < 0 ||
                           static_cast<int64_t>(rows.size()) < config.frame_count);
       row += config.frame_step) {
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

absl::StatusOr<ExperimentResult> RunExperiment(const ExperimentRequest& request,
                                               std::ostream& progress) {
  ORPOSE_ASSIGN_OR_RETURN(const ExperimentConfig config, LoadExperimentConfig(request));
  ORPOSE_ASSIGN_OR_RETURN(std::unique_ptr<DatasetReader> reader,
                          DatasetReader::Open(config.dataset_path));
  const DatasetHeader& header = reader->header();
  ORPOSE_ASSIGN_OR_RETURN(const Skeleton skeleton,
                          LoadDatasetSkeleton(header, config.dataset_path));
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<double> bone_lengths,
                          ReadBoneLengths(request, config, header, skeleton));
  ORPOSE_ASSIGN_OR_RETURN(std::vector<int64_t> rows,
                          SelectRows(request, config, reader->num_frames()));

  const RunContext context{skeleton, header.cameras, bone_lengths};
  std::vector<FrameObservations> observations;  // for the sequence stages
  ORPOSE_ASSIGN_OR_RETURN(StageOutputs outputs,
                          RunFrameStages(config, context, reader.get(), std::move(rows),
                                         &observations, progress));
  RunSequenceStages(config, context, observations, &outputs);

  const ExperimentResult result = SummarizeRun(request, config, skeleton, outputs);
  ORPOSE_RETURN_IF_ERROR(
      WriteRunOutputs(request, config, skeleton, outputs, result, reader->num_frames()));
  return result;
}

}  // namespace orpose
