#ifndef ORPOSE_EXPERIMENTS_EXPERIMENT_CONFIG_H_
#define ORPOSE_EXPERIMENTS_EXPERIMENT_CONFIG_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "fusion/fusion.h"
#include "solvers/registry.h"
#include "yaml-cpp/yaml.h"

namespace orpose {

// One `orpose run`: the config file, its command-line overrides, and the flags that replace
// the config's dataset and output directory when not empty.
struct ExperimentRequest {
  std::string config_path;
  std::vector<std::string> overrides;  // "a.b[1].c=value", applied in order
  std::string dataset_path;            // replaces `dataset:` when set
  std::string output_dir;              // replaces `outputs.dir` when set
};

// An experiment config (schema in README.md, "Experiment configs"), read strictly, with the
// request's overrides and flags applied.
struct ExperimentConfig {
  std::string dataset_path;
  int64_t frame_start = 0;
  int64_t frame_count = -1;  // -1: to the end
  int64_t frame_step = 1;
  std::string bone_lengths = "dataset";  // "dataset" or a bone-lengths YAML file
  FusionOptions fusion;
  std::vector<SolverStage> stages;  // frame stages first, then sequence stages
  std::string output_dir;
  YAML::Node document;  // the config after the overrides (written as config.resolved.yaml)
};

// Reads the `pipeline:` list of `root` into `stages`, in order; a frame stage may not follow a
// sequence stage, and a sequence stage needs a frame stage before it to seed it.
absl::Status ReadPipeline(const ConfigNode& root, std::vector<SolverStage>* stages);

// Loads the request's config file, applies the overrides and reads it; errors name the file,
// the line and the key path.
absl::StatusOr<ExperimentConfig> LoadExperimentConfig(const ExperimentRequest& request);

}  // namespace orpose

#endif  // ORPOSE_EXPERIMENTS_EXPERIMENT_CONFIG_H_
