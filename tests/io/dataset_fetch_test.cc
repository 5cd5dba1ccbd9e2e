// DatasetReader::FetchFrame + DecodeFrame (heatmaps inflated off the reading thread) equal
// ReadFrame bit for bit, and a corrupt chunk is caught by its checksum.

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <string>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "io/dataset.h"
#include "tests/testing/cli.h"
#include "tests/testing/files.h"

namespace orpose {
namespace {

using ::testing::HasSubstr;

void ExpectFetchEqualsRead(const std::string& path, int64_t max_frames) {
  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok()) << reader.status();
  const int64_t frames = std::min((*reader)->num_frames(), max_frames);
  for (int64_t f = 0; f < frames; ++f) {
    absl::StatusOr<Frame> read = (*reader)->ReadFrame(f);
    ASSERT_TRUE(read.ok()) << read.status();
    absl::StatusOr<FetchedFrame> fetched = (*reader)->FetchFrame(f);
    ASSERT_TRUE(fetched.ok()) << fetched.status();
    ASSERT_TRUE(fetched->pending) << path << ": expected the raw-chunk path";
    ASSERT_TRUE((*reader)->DecodeFrame(&*fetched).ok());
    const Frame& decoded = fetched->frame;
    const std::vector<float>& a = read->heatmaps.values();
    const std::vector<float>& b = decoded.heatmaps.values();
    ASSERT_EQ(a.size(), b.size());
    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(float)), 0) << "frame " << f;
    for (int v = 0; v < read->heatmaps.views(); ++v) {
      EXPECT_EQ(read->heatmaps.heatmap_from_image(v).matrix(),
                decoded.heatmaps.heatmap_from_image(v).matrix());
    }
    EXPECT_EQ(read->info.sequence, decoded.info.sequence);
    EXPECT_EQ(read->imu_directions, decoded.imu_directions);
    ASSERT_EQ(read->ground_truth.has_value(), decoded.ground_truth.has_value());
    if (read->ground_truth) EXPECT_EQ(*read->ground_truth, *decoded.ground_truth);
  }
}

TEST(DatasetFetchTest, WrittenDatasetDecodesAsReadFrame) {
  const std::string path = testing::TempPath("fetch.h5");
  ASSERT_TRUE(orpose::testing::WriteSceneDataset(path, 6).ok());
  ExpectFetchEqualsRead(path, 6);

  auto reader = DatasetReader::Open(path);
  ASSERT_TRUE(reader.ok());
  absl::StatusOr<FetchedFrame> fetched = (*reader)->FetchFrame(2);
  ASSERT_TRUE(fetched.ok());
  fetched->heatmaps[fetched->heatmaps.size() / 2] ^= 0x10;  // one bit of the stored chunk
  const absl::Status corrupt = (*reader)->DecodeFrame(&*fetched);
  EXPECT_EQ(corrupt.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(corrupt.message(), HasSubstr(path));
  EXPECT_THAT(corrupt.message(), HasSubstr("/frames/heatmaps"));
  std::filesystem::remove(path);
}

// The older files (shuffle + deflate 4, no checksum) take the same path.
TEST(DatasetFetchTest, ShuffledDatasetDecodesAsReadFrame) {
  const std::filesystem::path path =
      std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "data" /
      "builtin.h5";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " absent";
  ExpectFetchEqualsRead(path.string(), 5);
}

}  // namespace
}  // namespace orpose
