#ifndef ORPOSE_EXPERIMENTS_SHARDS_H_
#define ORPOSE_EXPERIMENTS_SHARDS_H_

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "experiments/experiment.h"
#include "experiments/run_stages.h"

namespace orpose {

// A sharded run: `orpose run --shard K/N` solves the K-th of N contiguous slices of the
// selected frames into `<output dir>.shard-K-of-N`, beside the usual outputs a shard.json
// holding what the merge needs (the request, the code version, the stage logs and PCKh
// counts); `orpose merge OUT DIR...` checks the shards belong together and writes into OUT
// what the unsharded run writes (the same predictions and figures; times add up).

// Parses "K/N" (1 <= K <= N) into index K - 1 and count N; `flag` is named in messages.
absl::Status ParseShard(absl::string_view text, absl::string_view flag, int* index, int* count);

// "<output_dir>.shard-K-of-N".
std::string ShardOutputDir(const std::string& output_dir, int index, int count);

// [begin, end) of the rows of shard `index` of `count`: the selection cut at i·rows/count,
// each cut moved to the nearest clip start when `clip_labels` (one per row: the sequence) is
// not empty, so that no clip is split. An empty shard (more shards than clips) is an error.
absl::StatusOr<std::pair<std::size_t, std::size_t>> ShardRange(
    std::size_t num_rows, const std::vector<std::string>& clip_labels, int index, int count);

// What a shard writes besides the run's outputs.
struct ShardInfo {
  int index = 0, count = 1;
  std::size_t selected_rows = 0;  // of the whole selection
  std::size_t begin = 0, end = 0;  // this shard's rows within it
  std::string skeleton_name;
  int64_t frames_in_file = 0;
};
absl::Status WriteShardRecord(const std::string& dir, const ExperimentRequest& request,
                              const ShardInfo& shard, const StageOutputs& outputs);

// Merges complete shard output directories (any order) into `output_dir`. Errors name the
// directory: not a complete shard output, a shard missing or given twice, shards of
// different counts, configs, datasets or code versions.
absl::StatusOr<ExperimentResult> MergeShards(const std::string& output_dir,
                                             const std::vector<std::string>& shard_dirs);

}  // namespace orpose

#endif  // ORPOSE_EXPERIMENTS_SHARDS_H_
