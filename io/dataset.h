#ifndef ORPOSE_IO_DATASET_H_
#define ORPOSE_IO_DATASET_H_

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/camera.h"
#include "core/frame.h"
#include "core/skeleton.h"

namespace orpose {

// What is constant over a dataset file (docs/dataset_format.md gives the HDF5 layout).
struct DatasetHeader {
  std::string skeleton_name;             // a preset in configs/skeletons/
  std::vector<std::string> joint_names;  // must match the preset's joints
  std::vector<std::string> imu_limb_names;  // "parent-child" per IMU limb
  // The camera calibrations (at least one; each with the same number of cameras V, in view
  // order). A frame's cameras are rigs[frame.info.rig].cameras (CamerasOf). A file with
  // /cameras holds one rig; a file with /rigs one per group, each sequence naming its rig.
  std::vector<CameraRig> rigs;
  int heatmap_height = 0, heatmap_width = 0;
  bool has_ground_truth = false;
  // Which 2D evidence the file holds: /frames/heatmaps (with their crop affines),
  // /frames/keypoints, or both. A keypoint-only file reads with heatmaps rendered from the
  // keypoints (core/keypoints.h, default KeypointRendering); heatmap_height/width are then
  // the rendering's size.
  bool has_heatmaps = true;
  bool has_keypoints = false;
  // Frames per second of the whole file (root attribute `fps`), when known: the rate of
  // every sequence that has no own rate in /labels/sequence_frame_rate_hz.
  std::optional<double> fps;
  // Mean bone lengths (bone order of the skeleton) from the generator's training frames.
  std::optional<std::vector<double>> bone_length_template_mm;
  std::string generator_config;  // resolved YAML of whatever made the file; may be empty

  int num_views() const { return rigs.empty() ? 0 : static_cast<int>(rigs[0].cameras.size()); }
  // The cameras of a frame's rig (info.rig must index `rigs`).
  const std::vector<Camera>& CamerasOf(const FrameInfo& info) const {
    return rigs[info.rig].cameras;
  }
};

// A header's rig table for a dataset with one calibration.
std::vector<CameraRig> SingleRig(std::vector<Camera> cameras, std::string name = "default");

// Streams a dataset frame by frame; never loads the heatmaps of all frames at once.
// Every malformed input gives a Status naming the file and the HDF5 field.
// A frame read in two steps (DatasetReader::FetchFrame, then DecodeFrame), so that the
// costly part can run on another thread than the reader's.
struct FetchedFrame {
  Frame frame;                          // complete but for the heatmaps when `pending`
  std::vector<Affine2d> heatmap_from_image;  // the heatmaps' crops when `pending`, per view
  std::vector<unsigned char> heatmaps;  // the heatmap chunk as stored (still filtered)
  std::vector<int> filters;             // H5Z filter ids, in the order applied
  uint32_t skipped_filters = 0;         // bit i set: filters[i] was not applied
  bool pending = false;
};

class DatasetReader {
 public:
  static absl::StatusOr<std::unique_ptr<DatasetReader>> Open(const std::string& path);
  virtual ~DatasetReader() = default;

  virtual const std::string& path() const = 0;
  virtual const DatasetHeader& header() const = 0;
  virtual int64_t num_frames() const = 0;
  // Reads and validates one frame (shapes, finite values, unit IMU directions or NaN).
  virtual absl::StatusOr<Frame> ReadFrame(int64_t index) = 0;
  // Like ReadFrame() without the heatmaps and crop affines (`heatmaps` left empty): the
  // labels, IMU directions and ground truth only, for summaries and metrics passes.
  virtual absl::StatusOr<Frame> ReadFrameMetadata(int64_t index);
  // ReadFrame() in two steps, equal to it bit for bit: FetchFrame on the thread that uses the
  // reader (all HDF5 calls; the heatmaps' chunk is left compressed when the file's filters
  // are shuffle, deflate and Fletcher32 and a chunk is one frame), DecodeFrame on any thread
  // (no HDF5 call; checks the checksum, inflates, validates the values). By default
  // FetchFrame is ReadFrame and DecodeFrame does nothing.
  virtual absl::StatusOr<FetchedFrame> FetchFrame(int64_t index);
  virtual absl::Status DecodeFrame(FetchedFrame* fetched) const;
};

// The skeleton preset a dataset names (/skeleton attribute name), checked against the header
// with CheckHeaderMatchesSkeleton; an unknown preset is an error naming the dataset `path`.
absl::StatusOr<Skeleton> LoadDatasetSkeleton(const DatasetHeader& header, const std::string& path);

// Checks that a dataset was made for `skeleton`: same preset name, same joint names in the
// same order, IMU limb names "parent-child" in the skeleton's IMU limb order or none at all
// (B = 0: a capture without IMUs), and a bone
// length template (when present) with one length per bone. `path` is used in messages.
absl::Status CheckHeaderMatchesSkeleton(const DatasetHeader& header, const Skeleton& skeleton,
                                        const std::string& path);

// The IMU limb name the datasets use for a limb: "<parent joint>-<child joint>".
std::string ImuLimbName(const Skeleton& skeleton, int imu_limb);

// The format versions (root attribute `format_version`): 1 has one camera table, /cameras;
// 2 has /rigs (several calibrations) instead. The writer writes 1 whenever the header has one
// rig, so that older readers read it; the reader reads both.
inline constexpr int kDatasetFormatVersion = 1;
inline constexpr int kDatasetFormatVersionRigs = 2;

// Writes `<path>.tmp-<pid>` and renames it to `path` on Close(); a writer destroyed without
// a successful Close() removes its temporary file, so a dataset is complete or absent.
// Each frame's info.rig and info.frame_rate_hz (0: unknown) are its sequence's: the same for
// every frame of a sequence, stored once per sequence.
class DatasetWriter {
 public:
  static absl::StatusOr<std::unique_ptr<DatasetWriter>> Create(const std::string& path,
                                                               const DatasetHeader& header);
  virtual ~DatasetWriter() = default;
  virtual absl::Status Append(const Frame& frame) = 0;
  virtual absl::Status Close() = 0;
};

}  // namespace orpose

#endif  // ORPOSE_IO_DATASET_H_
