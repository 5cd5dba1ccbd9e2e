// The library without the CLI: open a dataset, build a two-stage pipeline from YAML through
// the solver registry, solve a few frames and print each stage's mean joint error.
//
//   build/bin/orpose_api_example data/builtin.h5 [frames]

#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "core/skeleton.h"
#include "io/config.h"
#include "io/dataset.h"
#include "io/skeleton_io.h"
#include "solvers/registry.h"

namespace {

int Fail(const absl::Status& status) {
  std::cerr << "orpose_api_example: " << status.message() << "\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: orpose_api_example DATASET.h5 [frames]\n";
    return 2;
  }
  const int frames = argc > 2 ? std::atoi(argv[2]) : 10;
  absl::StatusOr<std::unique_ptr<orpose::DatasetReader>> reader =
      orpose::DatasetReader::Open(argv[1]);
  if (!reader.ok()) return Fail(reader.status());
  const orpose::DatasetHeader& header = (*reader)->header();
  absl::StatusOr<orpose::Skeleton> skeleton = orpose::LoadSkeletonPreset(header.skeleton_name);
  if (!skeleton.ok()) return Fail(skeleton.status());
  if (!header.bone_length_template_mm.has_value()) {
    return Fail(absl::InvalidArgumentError("the dataset has no bone-length template"));
  }

  // The stages, as a config's `pipeline:` would list them.
  std::vector<orpose::SolverStage> stages;
  for (const char* text : {"type: triangulate", "type: orpsm\nbins: 16"}) {
    absl::StatusOr<orpose::ConfigNode> options = orpose::ConfigNode::FromString(text, "stage");
    if (!options.ok()) return Fail(options.status());
    absl::StatusOr<orpose::SolverStage> stage = orpose::CreateSolverStage(*options);
    if (!stage.ok()) return Fail(stage.status());
    stages.push_back(std::move(*stage));
  }

  for (int64_t row = 0; row < std::min<int64_t>(frames, (*reader)->num_frames()); ++row) {
    absl::StatusOr<orpose::Frame> frame = (*reader)->ReadFrame(row);
    if (!frame.ok()) return Fail(frame.status());
    const orpose::PoseEstimate* previous = nullptr;
    std::vector<orpose::PoseEstimate> poses(stages.size());
    std::cout << "frame " << row;
    for (std::size_t s = 0; s < stages.size(); ++s) {
      const orpose::PoseProblem problem{*skeleton, header.CamerasOf(frame->info), *frame,
                                        *header.bone_length_template_mm, previous};
      absl::StatusOr<orpose::SolveResult> result = stages[s].frame_solver->Solve(problem);
      if (!result.ok()) return Fail(result.status());
      poses[s] = result->pose;
      previous = &poses[s];
      if (frame->ground_truth.has_value()) {
        const double error = (poses[s].joints - *frame->ground_truth).colwise().norm().mean();
        std::cout << "  " << stages[s].type << " " << error << " mm";
      }
    }
    std::cout << "\n";
  }
  return 0;
}
