// `orpose import`: a keypoint-only dataset (io/dataset.h) from a researcher's own files —
// a calibration (io/calibration.h), one keypoint folder or file per camera
// (io/keypoint_import.h) and optionally a ground-truth table. docs/own_data.md walks through it.

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "core/status_macros.h"
#include "examples/commands.h"
#include "gflags/gflags.h"
#include "io/calibration.h"
#include "io/dataset.h"
#include "io/imu_import.h"
#include "io/keypoint_import.h"
#include "io/skeleton_io.h"
#include "sim/motion.h"
#include "solvers/triangulation.h"

DEFINE_string(calib, "", "import: calibration file(s), comma-separated or repeated");
DEFINE_string(calib_format, "toml", "import: toml | easymocap | opencv | totalcapture | h36m");
DEFINE_string(units, "", "import: units of the calibration's translations: m | cm | mm (default: the format's)");
DEFINE_string(h36m_subject, "S1", "import: the Human3.6M subject whose cameras to read");
DEFINE_string(keypoints, "",
              "import: one keypoint folder (JSON) or .npy file per camera, comma-separated or "
              "repeated, in the calibration's camera order (or named after the cameras)");
DEFINE_string(keypoint_format, "openpose_body25",
              "import: openpose_body25 | openpose_coco18 | coco17 | halpe26 | npy");
DEFINE_string(skeleton, "", "import: the skeleton preset of the dataset (configs/skeletons/)");
DEFINE_string(ground_truth, "",
              "import: optional ground truth: a CSV (frame,<joint>_x,...; mm), a .trc file or a "
              "Total Capture gt_skel_gbl_pos.txt");
DEFINE_string(ground_truth_format, "",
              "import: csv | trc | totalcapture (default: by the file name: .trc, *.txt, else csv)");
DEFINE_string(heatmaps, "",
              "import: detector heatmaps [F, V, J, H, W]: .npy, .npz (heatmaps + crops) or .h5 "
              "(/heatmaps + /crops)");
DEFINE_string(heatmap_crops, "",
              "import: the heatmaps' crop boxes: x0,y0,x1,y1 (every frame and view) or a "
              ".npy/.npz [F, V, 4] or [V, 4] (default: the heatmap file's crops)");
DEFINE_string(imu, "",
              "import: IMU orientations: a Total Capture .sensors file, or a quaternion table "
              "(.npy/.npz [F, B, 4] or CSV; w x y z per IMU limb)");
DEFINE_string(imu_calib_ref, "",
              "import: world_from_inertial per sensor (Total Capture *_calib_imu_ref.txt layout)");
DEFINE_string(imu_calib_bone, "",
              "import: bone_from_sensor per sensor (Total Capture *_calib_imu_bone.txt layout)");
DEFINE_string(imu_limb_axis, "fit",
              "import: the limb's axis in its bone frame: fit (from --ground_truth) | x | y | z | "
              "-x | -y | -z | ax,ay,az");
DEFINE_string(bone_lengths, "",
              "import: a bone-length file (YAML); default: estimated from the triangulated "
              "keypoints (median per bone)");
DEFINE_double(fps, 0.0, "import: frames per second of the capture (written to the dataset)");
DEFINE_string(sequence, "capture", "import: the sequence (clip) name of the frames");

namespace orpose {
namespace {

// Every value of a flag given once or more, each split at commas.
std::vector<std::string> RepeatedFlag(const CommandContext& context, const std::string& name) {
  std::vector<std::string> values;
  for (const std::string& value : context.Values(name)) {
    for (absl::string_view part : absl::StrSplit(value, ',', absl::SkipEmpty())) {
      values.emplace_back(part);
    }
  }
  return values;
}

absl::StatusOr<double> UnitScale(const std::string& units) {
  if (units.empty()) return 0.0;
  if (units == "m") return 1000.0;
  if (units == "cm") return 10.0;
  if (units == "mm") return 1.0;
  return absl::InvalidArgumentError(
      absl::StrCat("--units: expected m, cm or mm, found '", units, "'"));
}

// Sources in camera order: by name when every camera's name is in exactly one source's file
// name, else in the order given. Prints how it matched.
absl::StatusOr<std::vector<std::string>> MatchSources(const std::vector<Camera>& cameras,
                                                      const std::vector<std::string>& sources) {
  if (sources.size() != cameras.size()) {
    return absl::InvalidArgumentError(absl::StrCat("--keypoints: ", sources.size(),
                                                   " sources for the ", cameras.size(),
                                                   " cameras of the calibration"));
  }
  std::vector<std::string> matched;
  for (const Camera& camera : cameras) {
    std::vector<std::string> hits;
    for (const std::string& source : sources) {
      if (absl::StrContains(std::filesystem::path(source).filename().string(), camera.name)) {
        hits.push_back(source);
      }
    }
    if (hits.size() != 1) break;
    matched.push_back(hits[0]);
  }
  std::vector<std::string> unique = matched;
  std::sort(unique.begin(), unique.end());
  const bool by_name = matched.size() == cameras.size() &&
                       std::unique(unique.begin(), unique.end()) == unique.end();
  std::cout << "orpose import: keypoints matched to cameras "
            << (by_name ? "by name" : "in the order given") << ":\n";
  const std::vector<std::string>& result = by_name ? matched : sources;
  for (size_t v = 0; v < cameras.size(); ++v) {
    std::cout << "  " << cameras[v].name << " <- " << result[v] << "\n";
  }
  return result;
}

// Median length per bone over the frames where both ends triangulate (robust DLT of the
// keypoints); NotFound naming a bone that never does.
absl::StatusOr<std::vector<double>> EstimateBoneLengths(const Skeleton& skeleton,
                                                        const std::vector<Camera>& cameras,
                                                        const std::vector<Keypoints>& frames,
                                                        int* complete_frames) {
  std::vector<std::vector<double>> lengths(skeleton.num_bones());
  *complete_frames = 0;
  for (const Keypoints& frame : frames) {
    std::vector<std::optional<Eigen::Vector3d>> joints(skeleton.num_joints());
    int triangulated = 0;
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      std::vector<Observation2D> observations;
      for (size_t v = 0; v < cameras.size(); ++v) {
        const Eigen::Vector3d k = frame[v].col(j);
        if (IsDetected(k)) observations.push_back({static_cast<int>(v), k.head<2>(), k.z()});
      }
      const absl::StatusOr<TriangulatedPoint> point = TriangulateRobust(cameras, observations, {});
      if (point.ok()) {
        joints[j] = point->point_in_world;
        ++triangulated;
      }
    }
    if (triangulated == skeleton.num_joints()) ++*complete_frames;
    for (int b = 0; b < skeleton.num_bones(); ++b) {
      const Bone& bone = skeleton.bones[b];
      if (joints[bone.parent] && joints[bone.child]) {
        lengths[b].push_back((*joints[bone.child] - *joints[bone.parent]).norm());
      }
    }
  }
  std::vector<double> medians;
  for (int b = 0; b < skeleton.num_bones(); ++b) {
    std::vector<double>& values = lengths[b];
    if (values.empty()) {
      return absl::NotFoundError(absl::StrCat(
          "cannot estimate the length of bone ", skeleton.joint_names[skeleton.bones[b].parent],
          "-", skeleton.joint_names[skeleton.bones[b].child],
          ": its joints never triangulate; give --bone_lengths FILE"));
    }
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    medians.push_back(values[values.size() / 2]);
  }
  return medians;
}

// Frame f of the imported heatmaps as a stack with its crop affines.
HeatmapStack StackOf(const ImportedHeatmaps& heatmaps, int f) {
  HeatmapStack stack(heatmaps.views, heatmaps.joints, heatmaps.height, heatmaps.width);
  const float* values = heatmaps.frame(f);
  std::copy(values, values + stack.values().size(), stack.values().begin());
  for (int v = 0; v < heatmaps.views; ++v) {
    stack.set_heatmap_from_image(
        v, HeatmapFromCropBox(heatmaps.crops[static_cast<size_t>(f) * heatmaps.views + v],
                              heatmaps.height, heatmaps.width));
  }
  return stack;
}

// The keypoints of the heatmaps: each map's peak in image pixels, confidence = its value.
Keypoints PeaksOf(const HeatmapStack& stack) {
  Keypoints keypoints;
  for (int v = 0; v < stack.views(); ++v) {
    Eigen::Matrix3Xd view(3, stack.joints());
    for (int j = 0; j < stack.joints(); ++j) {
      const HeatmapPeak peak = FindPeak(stack, v, j);
      view.col(j) << peak.pixel_in_image, peak.value;
      if (!(peak.value > 0.0)) view.col(j) << NAN, NAN, 0.0;
    }
    keypoints.push_back(view);
  }
  return keypoints;
}

absl::StatusOr<std::vector<std::optional<Eigen::Matrix3Xd>>> ReadGroundTruth(
    const Skeleton& skeleton) {
  const std::string& path = FLAGS_ground_truth;
  std::string format = FLAGS_ground_truth_format;
  if (format.empty()) {
    format = absl::EndsWithIgnoreCase(path, ".trc")   ? "trc"
             : absl::EndsWithIgnoreCase(path, ".txt") ? "totalcapture"
                                                      : "csv";
  }
  if (format == "trc") return ReadGroundTruthTrc(path, skeleton);
  if (format == "csv") return ReadGroundTruthCsv(path, skeleton);
  if (format != "totalcapture") {
    return absl::InvalidArgumentError(absl::StrCat(
        "--ground_truth_format: expected csv, trc or totalcapture, found '", format, "'"));
  }
  // Inches, kept in the capture's own (Vicon) world frame, as calibration.txt is.
  sim::SourceUnits units;
  units.scale_to_mm = 25.4;
  ORPOSE_ASSIGN_OR_RETURN(const sim::MotionClip clip, sim::LoadPositionTableFile(path, units));
  return MapTotalCaptureJoints(clip.joint_names, clip.frames, skeleton, path);
}

// The IMU limb directions of the first `num_frames` frames from --imu and its calibrations.
absl::StatusOr<std::vector<ImuDirections>> ReadImuDirections(
    const Skeleton& skeleton, size_t num_frames,
    const std::vector<std::optional<Eigen::Matrix3Xd>>& truth) {
  const std::string& path = FLAGS_imu;
  SensorReadings readings;
  if (absl::EndsWithIgnoreCase(path, ".sensors")) {
    ORPOSE_ASSIGN_OR_RETURN(readings, ReadTotalCaptureSensors(path));
  } else {
    ORPOSE_ASSIGN_OR_RETURN(readings, ReadQuaternionTable(path, skeleton));
  }
  if (readings.frames.size() < num_frames) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": ", readings.frames.size(),
                                                   " frames, fewer than the ", num_frames,
                                                   " of the 2D input"));
  }
  if (readings.frames.size() > num_frames) {
    std::cout << "orpose import: " << path << ": using the first " << num_frames << " of "
              << readings.frames.size() << " IMU frames\n";
    readings.frames.resize(num_frames);
  }
  std::map<std::string, Eigen::Quaterniond> ref, bone;
  if (!FLAGS_imu_calib_ref.empty()) {
    ORPOSE_ASSIGN_OR_RETURN(ref, ReadTotalCaptureImuCalibration(FLAGS_imu_calib_ref));
  }
  if (!FLAGS_imu_calib_bone.empty()) {
    ORPOSE_ASSIGN_OR_RETURN(bone, ReadTotalCaptureImuCalibration(FLAGS_imu_calib_bone));
  }
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<int> sensors,
                          SensorOfEachLimb(readings, skeleton, path));
  ORPOSE_ASSIGN_OR_RETURN(const auto world_from_bone,
                          BoneOrientations(readings, sensors, ref, bone, path));
  std::vector<Eigen::Vector3d> axes;
  if (FLAGS_imu_limb_axis == "fit") {
    if (truth.empty()) {
      return absl::InvalidArgumentError(
          "--imu_limb_axis fit needs --ground_truth; give the axis (x, y, z, -x, ...) instead");
    }
    std::vector<double> errors;
    ORPOSE_ASSIGN_OR_RETURN(axes, FitLimbAxes(world_from_bone, truth, skeleton, &errors));
    std::cout << "orpose import: IMU limb axes fitted to the ground truth (mean angle to it):\n";
    for (int b = 0; b < skeleton.num_imu_limbs(); ++b) {
      std::cout << absl::StrFormat("  %s: (%.3f, %.3f, %.3f) %.1f deg\n",
                                   ImuLimbName(skeleton, b), axes[b].x(), axes[b].y(),
                                   axes[b].z(), errors[b]);
    }
  } else {
    ORPOSE_ASSIGN_OR_RETURN(const Eigen::Vector3d axis, ParseAxis(FLAGS_imu_limb_axis));
    axes.assign(skeleton.num_imu_limbs(), axis);
  }
  return LimbDirections(world_from_bone, axes);
}

absl::Status Import(const CommandContext& context) {
  if (FLAGS_out.empty()) return absl::InvalidArgumentError("--out is required");
  if (FLAGS_skeleton.empty()) return absl::InvalidArgumentError("--skeleton is required");
  ORPOSE_ASSIGN_OR_RETURN(const Skeleton skeleton, LoadSkeletonPreset(FLAGS_skeleton));
  ORPOSE_ASSIGN_OR_RETURN(const CalibrationFormat calib_format,
                          ParseCalibrationFormat(FLAGS_calib_format));
  CalibrationImportOptions calib_options;
  ORPOSE_ASSIGN_OR_RETURN(calib_options.scale_to_mm, UnitScale(FLAGS_units));
  calib_options.h36m_subject = FLAGS_h36m_subject;
  const std::vector<std::string> calib_paths = RepeatedFlag(context, "calib");
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<Camera> cameras,
                          ImportCalibration(calib_format, calib_paths, calib_options));
  const std::string calib_where = absl::StrJoin(calib_paths, ", ");
  ORPOSE_RETURN_IF_ERROR(CheckRig(cameras, calib_where));

  const std::vector<std::string> keypoint_sources = RepeatedFlag(context, "keypoints");
  if (keypoint_sources.empty() && FLAGS_heatmaps.empty()) {
    return absl::InvalidArgumentError("--keypoints or --heatmaps is required");
  }
  std::vector<std::string> sources;
  std::vector<std::vector<Eigen::Matrix3Xd>> per_view;
  if (!keypoint_sources.empty()) {
    ORPOSE_ASSIGN_OR_RETURN(const KeypointFormat format,
                            FindKeypointFormat(FLAGS_keypoint_format, &skeleton));
    ORPOSE_ASSIGN_OR_RETURN(const std::vector<std::vector<int>> map,
                            KeypointJointMap(format, skeleton));
    ORPOSE_ASSIGN_OR_RETURN(sources, MatchSources(cameras, keypoint_sources));
    for (const std::string& source : sources) {
      const int count = static_cast<int>(format.keypoints.size());
      ORPOSE_ASSIGN_OR_RETURN(std::vector<Eigen::Matrix3Xd> frames,
                              format.json ? ReadOpenPoseFolder(source, count)
                                          : ReadKeypointsNpy(source, count));
      if (!per_view.empty() && frames.size() != per_view[0].size()) {
        return absl::InvalidArgumentError(absl::StrCat(source, ": ", frames.size(),
                                                       " frames, but ", sources[0], " has ",
                                                       per_view[0].size()));
      }
      for (Eigen::Matrix3Xd& frame : frames) frame = MapKeypoints(frame, map);
      per_view.push_back(std::move(frames));
    }
  }
  ImportedHeatmaps heatmaps;
  if (!FLAGS_heatmaps.empty()) {
    ORPOSE_ASSIGN_OR_RETURN(heatmaps, ReadHeatmapArray(FLAGS_heatmaps,
                                                       static_cast<int>(cameras.size()),
                                                       skeleton.num_joints()));
    if (!FLAGS_heatmap_crops.empty()) {
      ORPOSE_RETURN_IF_ERROR(ReadCropBoxes(FLAGS_heatmap_crops, &heatmaps));
    } else if (heatmaps.crops.empty()) {
      return absl::InvalidArgumentError(absl::StrCat(
          FLAGS_heatmaps, ": no crop boxes in the file; give --heatmap_crops x0,y0,x1,y1 or a "
                          "file"));
    }
    if (!per_view.empty() && static_cast<size_t>(heatmaps.frames) != per_view[0].size()) {
      return absl::InvalidArgumentError(absl::StrCat(FLAGS_heatmaps, ": ", heatmaps.frames,
                                                     " frames, but the keypoints have ",
                                                     per_view[0].size()));
    }
  }
  const size_t num_frames = per_view.empty() ? heatmaps.frames : per_view[0].size();
  // The 2D evidence the checks and the bone lengths use: the keypoints, else the heatmaps' peaks.
  std::vector<Keypoints> frames(num_frames);
  for (size_t f = 0; f < num_frames; ++f) {
    if (per_view.empty()) {
      frames[f] = PeaksOf(StackOf(heatmaps, static_cast<int>(f)));
      continue;
    }
    for (size_t v = 0; v < cameras.size(); ++v) frames[f].push_back(per_view[v][f]);
  }
  ORPOSE_RETURN_IF_ERROR(CheckCamerasAgainstKeypoints(
      cameras, std::vector<Keypoints>(frames.begin(), frames.begin() + std::min<size_t>(num_frames, 200)),
      absl::StrCat(calib_where, " against --", per_view.empty() ? "heatmaps" : "keypoints")));

  DatasetHeader header;
  header.skeleton_name = skeleton.name;
  header.joint_names = skeleton.joint_names;
  header.rigs = SingleRig(cameras);
  header.has_heatmaps = !FLAGS_heatmaps.empty();
  header.has_keypoints = !per_view.empty();
  if (header.has_heatmaps) {
    header.heatmap_height = heatmaps.height;
    header.heatmap_width = heatmaps.width;
  }
  if (FLAGS_fps > 0.0) header.fps = FLAGS_fps;
  int complete_frames = 0;
  ORPOSE_ASSIGN_OR_RETURN(std::vector<double> estimated,
                          EstimateBoneLengths(skeleton, cameras, frames, &complete_frames));
  if (complete_frames == 0) {
    return absl::InvalidArgumentError(absl::StrCat(
        "no frame of ", num_frames, " has every joint of '", skeleton.name,
        "' seen by two cameras that agree: every frame would fail in triangulate; check the "
        "keypoint format, the camera order and the calibration"));
  }
  if (!FLAGS_bone_lengths.empty()) {
    ORPOSE_ASSIGN_OR_RETURN(header.bone_length_template_mm,
                            LoadBoneLengthsFile(skeleton, FLAGS_bone_lengths));
  } else {
    header.bone_length_template_mm = estimated;
  }
  std::vector<std::optional<Eigen::Matrix3Xd>> truth;
  if (!FLAGS_ground_truth.empty()) {
    ORPOSE_ASSIGN_OR_RETURN(truth, ReadGroundTruth(skeleton));
    header.has_ground_truth = true;
  }
  std::vector<ImuDirections> imu;
  if (!FLAGS_imu.empty()) {
    ORPOSE_ASSIGN_OR_RETURN(imu, ReadImuDirections(skeleton, num_frames, truth));
    for (int b = 0; b < skeleton.num_imu_limbs(); ++b) {
      header.imu_limb_names.push_back(ImuLimbName(skeleton, b));
    }
  }
  header.generator_config = absl::StrCat(
      "orpose import --calib ", calib_where, " --calib_format ", FLAGS_calib_format,
      sources.empty() ? "" : absl::StrCat(" --keypoints ", absl::StrJoin(sources, ","),
                                          " --keypoint_format ", FLAGS_keypoint_format),
      FLAGS_heatmaps.empty() ? "" : absl::StrCat(" --heatmaps ", FLAGS_heatmaps),
      FLAGS_imu.empty() ? "" : absl::StrCat(" --imu ", FLAGS_imu),
      " --skeleton ", FLAGS_skeleton, "\n");
  ORPOSE_ASSIGN_OR_RETURN(std::unique_ptr<DatasetWriter> writer,
                          DatasetWriter::Create(FLAGS_out, header));
  for (size_t f = 0; f < num_frames; ++f) {
    Frame frame;
    frame.index = static_cast<int64_t>(f);
    frame.info = {FLAGS_sequence, "", "", static_cast<int64_t>(f)};
    if (header.has_keypoints) frame.keypoints = frames[f];
    if (header.has_heatmaps) frame.heatmaps = StackOf(heatmaps, static_cast<int>(f));
    frame.imu_directions = imu.empty() ? ImuDirections(3, 0) : imu[f];
    if (header.has_ground_truth) {
      if (f >= truth.size() || !truth[f].has_value()) {
        return absl::InvalidArgumentError(absl::StrCat(
            FLAGS_ground_truth, ": frame ", f, " has no complete ground truth (every frame of the "
                                "capture needs one; cut the keypoints to the frames it covers)"));
      }
      frame.ground_truth = truth[f];
    }
    ORPOSE_RETURN_IF_ERROR(writer->Append(frame));
  }
  ORPOSE_RETURN_IF_ERROR(writer->Close());
  std::cout << absl::StrFormat(
      "orpose import: wrote %s: %d frames, %d cameras, skeleton %s, %s, %s, %s, bone lengths "
      "%s (%d frames with every joint triangulated)\n",
      FLAGS_out, num_frames, cameras.size(), skeleton.name,
      header.imu_limb_names.empty() ? std::string("no IMUs")
                                    : absl::StrCat(header.imu_limb_names.size(), " IMUs"),
      header.has_heatmaps ? (header.has_keypoints ? "keypoints + heatmaps" : "heatmaps")
                          : "keypoints",
      header.has_ground_truth ? "ground truth" : "no ground truth",
      !FLAGS_bone_lengths.empty() ? FLAGS_bone_lengths
      : per_view.empty()          ? "estimated from the heatmap peaks"
                                  : "estimated from the keypoints",
      complete_frames);
  return absl::OkStatus();
}

}  // namespace

int RunImportCommand(const CommandContext& context) {
  if (!context.positional.empty()) {
    return ReportError("import", absl::InvalidArgumentError(absl::StrCat(
                                     "unexpected argument '", context.positional[0], "'")));
  }
  const absl::Status status = Import(context);
  if (!status.ok()) return ReportError("import", status);
  return kExitOk;
}

}  // namespace orpose
