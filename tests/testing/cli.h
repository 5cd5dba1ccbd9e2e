#ifndef ORPOSE_TESTS_TESTING_CLI_H_
#define ORPOSE_TESTS_TESTING_CLI_H_

// Helpers of the command-line tests (tests/examples/): running the built `orpose` and a dataset
// rendered from known poses (small files: tests/testing/files.h).

#include <string>

#include "absl/status/status.h"

namespace orpose::testing {

struct CommandResult {
  int exit_code = -1;   // 128 + signal when a signal ended the command
  std::string output;   // stdout and stderr
};

// Runs `orpose <arguments>` (ORPOSE_CLI_PATH) through the shell.
CommandResult RunCli(const std::string& arguments);

// A totalcapture16 dataset at `path`: 4 ring cameras, 64 × 64 noise-free heatmaps of
// `frames` standing poses (root moving 100 mm a frame), ground truth, the mean bone lengths.
absl::Status WriteSceneDataset(const std::string& path, int frames);

}  // namespace orpose::testing

#endif  // ORPOSE_TESTS_TESTING_CLI_H_
