// `orpose help <command>` lists the flags its synopsis names, wherever they are defined.
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/testing/cli.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::orpose::testing::CommandResult;
using ::orpose::testing::RunCli;

TEST(HelpTest, SweepListsTheRunFlagsItPassesOn) {
  const CommandResult help = RunCli("help sweep");
  EXPECT_EQ(help.exit_code, 0) << help.output;
  for (const char* flag : {"--config (", "--data (", "--out (", "--threads (", "--emit (",
                           "--shards (", "--slurm_cpus (", "--grid key.path", "--set key.path"}) {
    EXPECT_THAT(help.output, HasSubstr(flag));
  }
  EXPECT_THAT(help.output, HasSubstr("Passed to\n  every run"));
  EXPECT_THAT(help.output, Not(HasSubstr("--shard (")));
}

TEST(HelpTest, OnlyTheSynopsisNamesFlags) {
  const CommandResult merge = RunCli("help merge");
  EXPECT_EQ(merge.exit_code, 0) << merge.output;
  EXPECT_THAT(merge.output, Not(HasSubstr("--shard (")))
      << "named in merge's description, not its synopsis";
  const CommandResult run = RunCli("help run");
  EXPECT_THAT(run.output, HasSubstr("--shard ("));
  EXPECT_THAT(run.output, HasSubstr("--threads ("));
}

}  // namespace
}  // namespace orpose
