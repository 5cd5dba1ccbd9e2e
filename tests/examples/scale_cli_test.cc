// The flags and commands of threads, shards and sweeps: bad values exit 2 naming the flag.

#include <sys/wait.h>

#include <cstdio>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/cli.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;

using testing::CommandResult;
using testing::RunCli;

TEST(ScaleCliTest, BadShardThreadsAndEmitValuesExitTwo) {
  for (const char* shard : {"0/2", "3/2", "x", "1/"}) {
    const CommandResult result = RunCli(std::string("run --config c.yaml --shard ") + shard);
    EXPECT_EQ(result.exit_code, 2) << shard;
    EXPECT_THAT(result.output, HasSubstr("--shard")) << shard;
  }
  CommandResult threads = RunCli("run --config c.yaml --threads=-3");
  EXPECT_EQ(threads.exit_code, 2);
  EXPECT_THAT(threads.output, HasSubstr("--threads"));
  CommandResult emit = RunCli("run --config c.yaml --emit pbs");
  EXPECT_EQ(emit.exit_code, 2);
  EXPECT_THAT(emit.output, HasSubstr("--emit"));
}

TEST(ScaleCliTest, MergeAndSweepReportBadInput) {
  CommandResult merge = RunCli("merge /tmp/orpose_scale_cli_out /nonexistent/shard");
  EXPECT_EQ(merge.exit_code, 2);
  EXPECT_THAT(merge.output, HasSubstr("/nonexistent/shard"));
  CommandResult alone = RunCli("merge /tmp/orpose_scale_cli_out");
  EXPECT_EQ(alone.exit_code, 2);
  CommandResult grid = RunCli("sweep --config c.yaml --grid 'bins=8' --out /tmp/orpose_scale_cli");
  EXPECT_EQ(grid.exit_code, 2);
  EXPECT_THAT(grid.output, HasSubstr("--grid bins=8"));
  CommandResult no_out = RunCli("sweep --config c.yaml");
  EXPECT_EQ(no_out.exit_code, 2);
  EXPECT_THAT(no_out.output, HasSubstr("--out"));
}

}  // namespace
}  // namespace orpose
