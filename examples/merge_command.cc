// `orpose merge OUT DIR...`: the shards of one run into what the unsharded run writes.

#include <iostream>
#include <string>
#include <vector>

#include "examples/commands.h"
#include "experiments/shards.h"

namespace orpose {

int RunMergeCommand(const CommandContext& context) {
  if (context.positional.size() < 2) {
    return ReportError("merge", absl::InvalidArgumentError(
                                    "expected an output directory and shard directories"));
  }
  const std::string out = context.positional.front();
  const std::vector<std::string> shards(context.positional.begin() + 1, context.positional.end());
  absl::StatusOr<ExperimentResult> result = MergeShards(out, shards);
  if (!result.ok()) return ReportError("merge", result.status());
  std::cout << result->metrics_markdown << "\nMerged " << shards.size() << " shards into " << out
            << "/\n";
  return kExitOk;
}

}  // namespace orpose
