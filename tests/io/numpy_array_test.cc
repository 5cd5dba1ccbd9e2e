// numpy arrays: .npy images, .npz archives (stored and deflated, written here with libzip as
// np.savez / np.savez_compressed write them), heatmaps with crop boxes, and the errors.

#include "io/numpy_array.h"

#include <zip.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/keypoint_import.h"
#include "tests/testing/files.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;
using testing::NpyImage;
using testing::TempPath;

// An .npz of `members` (name → .npy image), deflated or stored.
std::string WriteNpz(const std::string& name, const std::map<std::string, std::string>& members,
                     bool deflate) {
  const std::string path = TempPath(name);
  std::filesystem::remove(path);
  int error = 0;
  zip_t* archive = zip_open(path.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &error);
  EXPECT_NE(archive, nullptr);
  for (const auto& [member, bytes] : members) {
    zip_source_t* source = zip_source_buffer(archive, bytes.data(), bytes.size(), 0);
    const zip_int64_t index = zip_file_add(archive, (member + ".npy").c_str(), source, 0);
    EXPECT_GE(index, 0);
    zip_set_file_compression(archive, index, deflate ? ZIP_CM_DEFLATE : ZIP_CM_STORE, 0);
  }
  EXPECT_EQ(zip_close(archive), 0);
  return path;
}

TEST(NumpyArrayTest, ParsesNpy) {
  absl::StatusOr<NumpyArray> array =
      ParseNpy(NpyImage({2, 3}, std::vector<double>{1, 2, 3, 4, 5, 6}), "a.npy");
  ASSERT_TRUE(array.ok()) << array.status();
  EXPECT_EQ(array->shape, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(array->values[5], 6.0);
  EXPECT_THAT(ParseNpy(NpyImage({2, 4}, std::vector<double>{1, 2, 3}), "a.npy").status().message(),
              HasSubstr("a.npy: expected 64 bytes for shape (2, 4), found 24"));
  EXPECT_THAT(ParseNpy(NpyImage({99999, 99999, 99999}, std::vector<double>{}), "a.npy")
                  .status()
                  .message(),
              HasSubstr("more than 268435456 values"));
  EXPECT_THAT(ParseNpy("\x93NUMPY", "a.npy").status().message(), HasSubstr("not a .npy file"));
}

TEST(NumpyArrayTest, ReadsStoredAndDeflatedNpz) {
  std::vector<double> keypoints;
  for (int i = 0; i < 2 * 3 * 3; ++i) keypoints.push_back(i % 3 == 2 ? 0.9 : 10.0 + i);
  for (bool deflate : {false, true}) {
    const std::string path = WriteNpz(deflate ? "c.npz" : "s.npz",
                                      {{"keypoints", NpyImage({2, 3, 3}, keypoints)},
                                       {"other", NpyImage({1}, std::vector<double>{7})}},
                                      deflate);
    absl::StatusOr<NumpyArray> other = ReadNumpyArray(path, "other");
    ASSERT_TRUE(other.ok()) << other.status();
    EXPECT_EQ(other->values, std::vector<double>{7});
    absl::StatusOr<std::vector<Eigen::Matrix3Xd>> frames = ReadKeypointsNpy(path, 3);
    ASSERT_TRUE(frames.ok()) << frames.status();
    EXPECT_EQ((*frames)[1].col(2), Eigen::Vector3d(25.0, 26.0, 0.9));
    EXPECT_THAT(ReadNumpyArray(path, "missing").status().message(),
                HasSubstr("no array 'missing' (found: keypoints, other)"));
    EXPECT_THAT(ReadNumpyArray(path, "").status().message(), HasSubstr("expected one array"));
  }
  const std::string junk = TempPath("junk.npz");
  std::ofstream(junk) << "PK not a zip";
  EXPECT_THAT(ReadNumpyArray(junk, "").status().message(),
              HasSubstr("cannot open the .npz (zip) archive"));
}

TEST(HeatmapArrayTest, ReadsMapsAndCrops) {
  // [F=2, V=1, J=2, H=2, W=3] with per-frame crops [2, 1, 4].
  std::vector<double> maps(2 * 2 * 6);
  for (size_t i = 0; i < maps.size(); ++i) maps[i] = 0.01 * i;
  const std::string path = WriteNpz(
      "h.npz",
      {{"heatmaps", NpyImage({2, 1, 2, 2, 3}, maps)},
       {"crops", NpyImage({2, 1, 4}, std::vector<double>{100, 50, 160, 90, 0, 0, 30, 20})}},
      true);
  absl::StatusOr<ImportedHeatmaps> heatmaps = ReadHeatmapArray(path, 1, 2);
  ASSERT_TRUE(heatmaps.ok()) << heatmaps.status();
  EXPECT_EQ(heatmaps->width, 3);
  EXPECT_FLOAT_EQ(heatmaps->frame(1)[0], 0.12f);
  EXPECT_EQ(heatmaps->crops[1], Eigen::Vector4d(0, 0, 30, 20));
  // Box (100, 50)–(160, 90) over a 3 × 2 map: 20 px per heatmap pixel; u = 100 → −0.5,
  // u = 160 → 2.5, v = 70 → 0.5.
  const Eigen::Matrix<double, 2, 3> affine = HeatmapFromCropBox(heatmaps->crops[0], 2, 3);
  EXPECT_TRUE((affine * Eigen::Vector3d(100, 50, 1)).isApprox(Eigen::Vector2d(-0.5, -0.5)));
  EXPECT_TRUE((affine * Eigen::Vector3d(160, 70, 1)).isApprox(Eigen::Vector2d(2.5, 0.5)));
  EXPECT_THAT(ReadHeatmapArray(path, 2, 2).status().message(),
              HasSubstr("heatmaps: expected shape (F, 2, 2, H, W)"));
  EXPECT_TRUE(ReadCropBoxes("1,2,11,22", &*heatmaps).ok());
  EXPECT_EQ(heatmaps->crops[1], Eigen::Vector4d(1, 2, 11, 22));
  EXPECT_THAT(ReadCropBoxes("5,0,1,1", &*heatmaps).message(),
              HasSubstr("crop box of frame 0 view 0: expected finite x0 < x1"));
}

}  // namespace
}  // namespace orpose
