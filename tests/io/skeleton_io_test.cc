#include "core/skeleton.h"

#include <fstream>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/skeleton_io.h"
#include "tests/testing/files.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

using ::testing::ElementsAre;
using ::testing::ElementsAreArray;
using ::testing::HasSubstr;
using testing::TempPath;
using testing::WriteTempFile;

std::vector<std::pair<std::string, std::string>> NamedPairs(const Skeleton& s,
                                                            const std::vector<Bone>& bones) {
  std::vector<std::pair<std::string, std::string>> pairs;
  for (const Bone& b : bones) pairs.emplace_back(s.joint_names[b.parent], s.joint_names[b.child]);
  return pairs;
}

TEST(SkeletonPresetTest, TotalCapture16) {
  const absl::StatusOr<Skeleton> loaded = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(loaded.ok()) << loaded.status();
  const Skeleton& s = *loaded;
  EXPECT_EQ(s.name, "totalcapture16");
  EXPECT_THAT(s.joint_names,
              ElementsAre("root", "rhip", "rkne", "rank", "lhip", "lkne", "lank", "belly", "neck",
                          "nose", "lsho", "lelb", "lwri", "rsho", "relb", "rwri"));
  // root→{rhip,lhip,belly}, rhip→rkne→rank, lhip→lkne→lank, belly→neck, neck→{nose,lsho,rsho},
  // lsho→lelb→lwri, rsho→relb→rwri.
  EXPECT_THAT(s.parents, ElementsAre(-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 8, 10, 11, 8, 13, 14));
  using P = std::pair<std::string, std::string>;
  EXPECT_THAT(NamedPairs(s, s.imu_limbs),
              ElementsAre(P{"rhip", "rkne"}, P{"rkne", "rank"}, P{"lhip", "lkne"},
                          P{"lkne", "lank"}, P{"lsho", "lelb"}, P{"lelb", "lwri"},
                          P{"rsho", "relb"}, P{"relb", "rwri"}));
  ASSERT_EQ(s.num_imu_limbs(), 8);
  ASSERT_EQ(s.imu_limb_bones.size(), 8u);
  for (int b = 0; b < 8; ++b) {
    EXPECT_EQ(s.bones[s.imu_limb_bones[b]].parent, s.imu_limbs[b].parent);
    EXPECT_EQ(s.bones[s.imu_limb_bones[b]].child, s.imu_limbs[b].child);
  }
  using G = JointGroup;
  EXPECT_THAT(s.groups, ElementsAre(G::kOther, G::kHip, G::kKnee, G::kAnkle, G::kHip, G::kKnee,
                                    G::kAnkle, G::kOther, G::kOther, G::kOther, G::kShoulder,
                                    G::kElbow, G::kWrist, G::kShoulder, G::kElbow, G::kWrist));
}

TEST(SkeletonPresetTest, BonesAreBreadthFirstWithOneBonePerNonRootJoint) {
  for (const char* name : {"totalcapture16", "h36m17"}) {
    const absl::StatusOr<Skeleton> s = LoadSkeletonPreset(name);
    ASSERT_TRUE(s.ok()) << s.status();
    ASSERT_EQ(s->num_bones(), s->num_joints() - 1) << name;
    std::vector<bool> reached(s->num_joints(), false);
    reached[0] = true;
    std::vector<int> depth(s->num_joints(), 0);
    int previous_depth = 0;
    for (const Bone& bone : s->bones) {
      EXPECT_TRUE(reached[bone.parent]) << name << ": parent after child";
      EXPECT_FALSE(reached[bone.child]) << name << ": joint reached twice";
      EXPECT_EQ(s->parents[bone.child], bone.parent);
      reached[bone.child] = true;
      depth[bone.child] = depth[bone.parent] + 1;
      EXPECT_GE(depth[bone.child], previous_depth) << name << ": not breadth-first";
      previous_depth = depth[bone.child];
    }
    const std::vector<std::vector<int>> children = s->Children();
    EXPECT_THAT(children[0], ElementsAre(1, 4, 7)) << name;
  }
}

TEST(SkeletonPresetTest, H36m17) {
  const absl::StatusOr<Skeleton> s = LoadSkeletonPreset("h36m17");
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_EQ(s->num_joints(), 17);
  EXPECT_THAT(s->joint_names,
              ElementsAre("root", "rhip", "rkne", "rank", "lhip", "lkne", "lank", "belly", "neck",
                          "nose", "head", "lsho", "lelb", "lwri", "rsho", "relb", "rwri"));
  EXPECT_THAT(s->parents,
              ElementsAre(-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 9, 8, 11, 12, 8, 14, 15));
  EXPECT_EQ(s->num_imu_limbs(), 8);
  EXPECT_EQ(s->groups[s->JointIndex("head")], JointGroup::kOther);
  EXPECT_EQ(s->groups[s->JointIndex("rwri")], JointGroup::kWrist);
  EXPECT_EQ(s->JointIndex("tail"), -1);
}

TEST(SkeletonPresetTest, UnknownPresetListsTheKnownOnes) {
  for (const char* name : {"totalcapture17", "../skeletons/h36m17", ""}) {
    const absl::StatusOr<Skeleton> s = LoadSkeletonPreset(name);
    ASSERT_FALSE(s.ok());
    EXPECT_EQ(s.status().code(), absl::StatusCode::kNotFound);
    EXPECT_THAT(s.status().message(), HasSubstr("h36m17"));
    EXPECT_THAT(s.status().message(), HasSubstr("totalcapture16"));
  }
}

constexpr char kGoodFile[] = R"(name: tiny
joints:
  - {name: pelvis, group: other}
  - {name: knee, parent: pelvis, group: knee}
  - {name: foot, parent: knee, group: ankle}
imu_limbs:
  - {parent: knee, child: foot}
)";

TEST(SkeletonFileTest, ReadsASmallFile) {
  const absl::StatusOr<Skeleton> s = LoadSkeletonFile(WriteTempFile("tiny.yaml", kGoodFile));
  ASSERT_TRUE(s.ok()) << s.status();
  EXPECT_THAT(s->parents, ElementsAre(-1, 0, 1));
  EXPECT_THAT(s->imu_limb_bones, ElementsAre(1));
}

TEST(SkeletonFileTest, ParentsMayComeAfterTheirChildren) {
  const absl::StatusOr<Skeleton> s = LoadSkeletonFile(WriteTempFile("order.yaml", R"(name: order
joints:
  - {name: a, group: other}
  - {name: c, parent: b, group: other}
  - {name: b, parent: a, group: other}
)"));
  ASSERT_TRUE(s.ok()) << s.status();
  ASSERT_EQ(s->num_bones(), 2);
  EXPECT_EQ(s->bones[0].child, 2);  // a→b before b→c
  EXPECT_EQ(s->bones[1].child, 1);
}

struct BadFileCase {
  std::string name;
  std::string text;
  std::vector<std::string> message_parts;
};

class SkeletonBadFileTest : public ::testing::TestWithParam<BadFileCase> {};

TEST_P(SkeletonBadFileTest, NamesFileKeyAndProblem) {
  const std::string path = WriteTempFile(GetParam().name + ".yaml", GetParam().text);
  const absl::StatusOr<Skeleton> s = LoadSkeletonFile(path);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), absl::StatusCode::kInvalidArgument) << s.status();
  EXPECT_THAT(s.status().message(), HasSubstr(path));
  for (const std::string& part : GetParam().message_parts) {
    EXPECT_THAT(s.status().message(), HasSubstr(part));
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SkeletonBadFileTest,
    ::testing::Values(
        BadFileCase{"misspelled_key",
                    "name: x\njoints:\n  - {name: a, group: other}\n  - {name: b, paren: a, group: hip}\n",
                    {"joints[1]", "paren"}},
        BadFileCase{"unknown_parent",
                    "name: x\njoints:\n  - {name: a, group: other}\n  - {name: b, parent: z, group: hip}\n",
                    {"joints[1].parent", "unknown joint 'z'"}},
        BadFileCase{"unknown_group",
                    "name: x\njoints:\n  - {name: a, group: other}\n  - {name: b, parent: a, group: hips}\n",
                    {"joints[1].group", "hips"}},
        BadFileCase{"missing_group", "name: x\njoints:\n  - {name: a}\n", {"group"}},
        BadFileCase{"root_with_parent",
                    "name: x\njoints:\n  - {name: a, parent: b, group: other}\n  - {name: b, parent: a, group: other}\n",
                    {"joints[0].parent", "root"}},
        BadFileCase{"cycle",
                    "name: x\njoints:\n  - {name: a, group: other}\n  - {name: b, parent: c, group: other}\n"
                    "  - {name: c, parent: b, group: other}\n",
                    {"cycle"}},
        BadFileCase{"duplicate_joint",
                    "name: x\njoints:\n  - {name: a, group: other}\n  - {name: a, parent: a, group: other}\n",
                    {"duplicate joint name 'a'"}},
        BadFileCase{"imu_limb_not_a_bone",
                    "name: x\njoints:\n  - {name: a, group: other}\n  - {name: b, parent: a, group: other}\n"
                    "  - {name: c, parent: b, group: other}\nimu_limbs:\n  - {parent: a, child: c}\n",
                    {"imu_limbs[0]", "not a bone"}},
        BadFileCase{"unknown_top_level_key",
                    "name: x\njoints:\n  - {name: a, group: other}\nimu_limb:\n  - {parent: a, child: c}\n",
                    {"imu_limb"}},
        BadFileCase{"no_joints", "name: x\n", {"joints"}}),
    [](const auto& info) { return info.param.name; });

TEST(SkeletonFileTest, MissingFileIsAnError) {
  const absl::StatusOr<Skeleton> s = LoadSkeletonFile("/nonexistent/skeleton.yaml");
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.status().message(), HasSubstr("/nonexistent/skeleton.yaml"));
}

Skeleton Tiny() { return *LoadSkeletonFile(WriteTempFile("tiny.yaml", kGoodFile)); }

TEST(BoneLengthsTest, LengthsAndTheirMean) {
  const Skeleton s = Tiny();
  Eigen::Matrix3Xd a(3, 3), b(3, 3);
  a << 0, 0, 0,  //
      0, 0, 0,   //
      0, -300, -700;
  b << 0, 30, 30,  //
      0, 0, 0,     //
      0, -40, -240;
  EXPECT_THAT(BoneLengths(s, a), ElementsAre(300.0, 400.0));
  EXPECT_THAT(BoneLengths(s, b), ElementsAre(50.0, 200.0));
  const absl::StatusOr<std::vector<double>> mean = MeanBoneLengths(s, {a, b});
  ASSERT_TRUE(mean.ok());
  EXPECT_THAT(*mean, ElementsAre(175.0, 300.0));
  EXPECT_FALSE(MeanBoneLengths(s, {}).ok());
  const absl::StatusOr<std::vector<double>> wrong = MeanBoneLengths(s, {a, Eigen::Matrix3Xd::Zero(3, 2)});
  ASSERT_FALSE(wrong.ok());
  EXPECT_THAT(wrong.status().message(), HasSubstr("pose 1 has 2 joints, expected 3"));
}

TEST(BoneLengthsTest, TheTestPoseKeepsItsBoneLengthsWhateverThePhase) {
  for (const char* name : {"totalcapture16", "h36m17"}) {
    const absl::StatusOr<Skeleton> s = LoadSkeletonPreset(name);
    ASSERT_TRUE(s.ok());
    const std::vector<double> rest =
        BoneLengths(*s, testing::StandingPose(*s, Eigen::Vector3d::Zero(), 0.0));
    for (double length : rest) EXPECT_GT(length, 50.0) << name;
    const Eigen::Matrix3Xd moved = testing::StandingPose(*s, Eigen::Vector3d(300, 0, 1000), 2.0);
    const std::vector<double> lengths = BoneLengths(*s, moved);
    for (int b = 0; b < s->num_bones(); ++b) EXPECT_NEAR(lengths[b], rest[b], 1e-9) << name;
    EXPECT_TRUE(moved.col(0).isApprox(Eigen::Vector3d(300, 0, 1000)));
  }
}

TEST(BoneLengthsTest, FileRoundTrip) {
  const absl::StatusOr<Skeleton> s = LoadSkeletonPreset("totalcapture16");
  ASSERT_TRUE(s.ok());
  std::vector<double> lengths;
  for (int b = 0; b < s->num_bones(); ++b) lengths.push_back(100.0 + 17.123456789012 * b);
  const std::string path = TempPath("lengths.yaml");
  ASSERT_TRUE(WriteBoneLengthsFile(*s, lengths, path).ok());
  const absl::StatusOr<std::vector<double>> read = LoadBoneLengthsFile(*s, path);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_THAT(*read, ElementsAreArray(lengths));
  EXPECT_FALSE(WriteBoneLengthsFile(*s, {1.0, 2.0}, path).ok());
}

TEST(BoneLengthsTest, BadFilesAreErrors) {
  const Skeleton s = Tiny();
  struct Case {
    std::string text;
    std::string part;
  };
  const std::vector<Case> cases = {
      {"skeleton: tiny\nbone_lengths_mm: {knee: 400}\n", "bone_lengths_mm.foot"},
      {"skeleton: other\nbone_lengths_mm: {knee: 400, foot: 300}\n", "expected 'tiny'"},
      {"skeleton: tiny\nbone_lengths_mm: {knee: -4, foot: 300}\n", "expected a finite length > 0"},
      {"skeleton: tiny\nbone_lengths_mm: {knee: 400, foot: 300, hand: 2}\n", "hand"},
      {"skeleton: tiny\nbone_lengths_mm: {knee: 400, foot: abc}\n", "bone_lengths_mm.foot"},
      {"skeleton: tiny\n", "bone_lengths_mm"},
  };
  for (const Case& c : cases) {
    const std::string path = WriteTempFile("bad_lengths.yaml", c.text);
    const absl::StatusOr<std::vector<double>> read = LoadBoneLengthsFile(s, path);
    ASSERT_FALSE(read.ok()) << c.text;
    EXPECT_THAT(read.status().message(), HasSubstr(c.part)) << c.text;
    EXPECT_THAT(read.status().message(), HasSubstr(path));
  }
}

}  // namespace
}  // namespace orpose
