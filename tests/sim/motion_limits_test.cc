// Unbounded motion input (issue 14, class 9): a BVH nested deeper than the parser allows and
// a motion path that is not a regular file are errors, not a stack overflow or an endless read.

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "sim/motion.h"

namespace orpose::sim {
namespace {

using ::testing::HasSubstr;

TEST(MotionLimitsTest, DeeplyNestedBvhIsAnError) {
  std::string bvh = "HIERARCHY\nROOT j0\n{\n  OFFSET 0 0 0\n  CHANNELS 0\n";
  constexpr int kDepth = 20000;
  for (int i = 1; i < kDepth; ++i) {
    bvh += "JOINT j" + std::to_string(i) + "\n{\n  OFFSET 0 0 1\n  CHANNELS 0\n";
  }
  for (int i = 0; i < kDepth; ++i) bvh += "}\n";
  bvh += "MOTION\nFrames: 1\nFrame Time: 0.1\n\n";
  const absl::StatusOr<MotionClip> clip = ParseBvh(bvh, "deep.bvh", SourceUnits());
  ASSERT_FALSE(clip.ok());
  EXPECT_THAT(clip.status().message(), HasSubstr("deep.bvh:"));
  EXPECT_THAT(clip.status().message(), HasSubstr("more than 256 levels"));
}

TEST(MotionLimitsTest, NonRegularFilesAreRefused) {
  for (const char* path : {"/dev/zero", "/"}) {
    const absl::StatusOr<MotionClip> bvh = LoadBvhFile(path, SourceUnits());
    ASSERT_FALSE(bvh.ok()) << path;
    EXPECT_THAT(bvh.status().message(), HasSubstr("not a regular file"));
    const absl::StatusOr<MotionClip> table = LoadPositionTableFile(path, SourceUnits());
    ASSERT_FALSE(table.ok()) << path;
    EXPECT_THAT(table.status().message(), HasSubstr("not a regular file"));
  }
}

}  // namespace
}  // namespace orpose::sim
