#include "io/keypoint_import.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "core/status_macros.h"
#include "io/npy.h"
#include "nlohmann/json.hpp"

namespace orpose {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const std::vector<std::string>& Body25() {
  static const auto* names = new std::vector<std::string>{
      "nose",   "neck", "rsho", "relb", "rwri", "lsho",    "lelb",      "lwri",  "midhip",
      "rhip",   "rkne", "rank", "lhip", "lkne", "lank",    "reye",      "leye",  "rear",
      "lear",   "lbigtoe", "lsmalltoe", "lheel", "rbigtoe", "rsmalltoe", "rheel"};
  return *names;
}
const std::vector<std::string>& Coco18() {
  static const auto* names = new std::vector<std::string>{
      "nose", "neck", "rsho", "relb", "rwri", "lsho", "lelb", "lwri", "rhip",
      "rkne", "rank", "lhip", "lkne", "lank", "reye", "leye", "rear", "lear"};
  return *names;
}
const std::vector<std::string>& Coco17() {
  static const auto* names = new std::vector<std::string>{
      "nose", "leye", "reye", "lear", "rear", "lsho", "rsho", "lelb", "relb",
      "lwri", "rwri", "lhip", "rhip", "lkne", "rkne", "lank", "rank"};
  return *names;
}
std::vector<std::string> Halpe26() {
  std::vector<std::string> names = Coco17();
  for (const char* name : {"head", "neck", "hip", "lbigtoe", "rbigtoe", "lsmalltoe", "rsmalltoe",
                           "lheel", "rheel"}) {
    names.push_back(name);
  }
  return names;
}

// A keypoint (u, v, c) as read: (0, 0, 0), c <= 0 or non-finite → not detected.
Eigen::Vector3d Detection(double u, double v, double c) {
  if (!(c > 0.0) || !std::isfinite(u) || !std::isfinite(v) || (u == 0.0 && v == 0.0)) {
    return Eigen::Vector3d(kNaN, kNaN, 0.0);
  }
  return Eigen::Vector3d(u, v, c);
}

}  // namespace

absl::StatusOr<KeypointFormat> FindKeypointFormat(const std::string& name,
                                                  const Skeleton* skeleton) {
  if (name == "openpose_body25") return KeypointFormat{name, Body25(), true};
  if (name == "openpose_coco18") return KeypointFormat{name, Coco18(), true};
  if (name == "coco17") return KeypointFormat{name, Coco17(), true};
  if (name == "halpe26") return KeypointFormat{name, Halpe26(), true};
  if (name == "npy" && skeleton != nullptr) {
    return KeypointFormat{name, skeleton->joint_names, false};
  }
  return absl::InvalidArgumentError(absl::StrCat("--keypoint_format: unknown format '", name,
                                                 "'; known: ", kKeypointFormatNames));
}

absl::StatusOr<std::vector<Eigen::Matrix3Xd>> ReadOpenPoseFolder(const std::string& folder,
                                                                 int num_keypoints) {
  if (!std::filesystem::is_directory(folder)) {
    return absl::NotFoundError(absl::StrCat(folder, ": not a folder of OpenPose JSON files"));
  }
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() == ".json") files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) return absl::NotFoundError(absl::StrCat(folder, ": no *.json files"));
  std::vector<Eigen::Matrix3Xd> frames;
  for (const std::string& file : files) {
    nlohmann::json document;
    try {
      std::ifstream in(file);
      document = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& error) {
      return absl::InvalidArgumentError(absl::StrCat(file, ": ", error.what()));
    }
    Eigen::Matrix3Xd frame(3, num_keypoints);
    frame.row(0).setConstant(kNaN);
    frame.row(1).setConstant(kNaN);
    frame.row(2).setZero();
    if (!document.is_object() || !document.contains("people") || !document["people"].is_array()) {
      return absl::InvalidArgumentError(absl::StrCat(file, ": people: expected an array"));
    }
    double best = -1.0;
    const nlohmann::json& people = document["people"];
    for (size_t p = 0; p < people.size(); ++p) {
      if (!people[p].is_object()) {
        return absl::InvalidArgumentError(
            absl::StrCat(file, ": people[", p, "]: expected an object"));
      }
      const nlohmann::json& values = people[p].value("pose_keypoints_2d", nlohmann::json());
      if (!values.is_array() || values.size() != static_cast<size_t>(3 * num_keypoints)) {
        return absl::InvalidArgumentError(
            absl::StrCat(file, ": people[", p, "].pose_keypoints_2d: expected ", 3 * num_keypoints,
                         " numbers (", num_keypoints, " keypoints × (u, v, c)), found ",
                         values.is_array() ? values.size() : 0));
      }
      Eigen::Matrix3Xd person(3, num_keypoints);
      double sum = 0.0;
      for (int k = 0; k < num_keypoints; ++k) {
        double triple[3];
        for (int i = 0; i < 3; ++i) {
          const nlohmann::json& value = values[3 * k + i];
          if (!value.is_number()) {
            return absl::InvalidArgumentError(absl::StrCat(
                file, ": people[", p, "].pose_keypoints_2d[", 3 * k + i, "]: expected a number"));
          }
          triple[i] = value.get<double>();
        }
        person.col(k) = Detection(triple[0], triple[1], triple[2]);
        sum += person(2, k);
      }
      if (sum > best) {
        best = sum;
        frame = person;
      }
    }
    frames.push_back(frame);
  }
  return frames;
}

absl::StatusOr<std::vector<Eigen::Matrix3Xd>> ReadKeypointsNpy(const std::string& path,
                                                               int num_keypoints) {
  absl::StatusOr<NpyFrames> read =
      ReadNpyFrames(path, num_keypoints, "");
  if (!read.ok()) return read.status();
  const std::vector<double>& values = read->values;
  std::vector<Eigen::Matrix3Xd> frames(read->frames, Eigen::Matrix3Xd(3, num_keypoints));
  for (int64_t f = 0; f < read->frames; ++f) {
    for (int k = 0; k < num_keypoints; ++k) {
      const double* v = &values[(f * num_keypoints + k) * 3];
      frames[f].col(k) = Detection(v[0], v[1], v[2]);
    }
  }
  return frames;
}

absl::StatusOr<std::vector<std::vector<int>>> KeypointJointMap(const KeypointFormat& format,
                                                               const Skeleton& skeleton) {
  auto index = [&format](const std::string& name) {
    const auto it = std::find(format.keypoints.begin(), format.keypoints.end(), name);
    return it == format.keypoints.end() ? -1 : static_cast<int>(it - format.keypoints.begin());
  };
  auto first_of = [&index](std::initializer_list<std::vector<std::string>> choices) {
    for (const std::vector<std::string>& names : choices) {
      std::vector<int> sources;
      for (const std::string& name : names) sources.push_back(index(name));
      if (std::find(sources.begin(), sources.end(), -1) == sources.end()) return sources;
    }
    return std::vector<int>();
  };
  const std::vector<int> pelvis = first_of({{"midhip"}, {"hip"}, {"root"}, {"lhip", "rhip"}});
  const std::vector<int> neck = first_of({{"neck"}, {"lsho", "rsho"}});
  std::vector<std::vector<int>> map;
  for (const std::string& joint : skeleton.joint_names) {
    std::vector<int> sources;
    if (index(joint) >= 0) {
      sources = {index(joint)};
    } else if (joint == "root" || joint == "midhip" || joint == "hip" || joint == "pelvis") {
      sources = pelvis;
    } else if (joint == "neck") {
      sources = neck;
    } else if (joint == "belly" && !pelvis.empty() && !neck.empty()) {
      sources = pelvis;
      sources.insert(sources.end(), neck.begin(), neck.end());
    }
    if (sources.empty()) {
      return absl::NotFoundError(absl::StrCat(
          "--keypoint_format ", format.name, ": skeleton '", skeleton.name, "' joint '", joint,
          "' has no keypoint in the format (keypoints: ", absl::StrJoin(format.keypoints, ", "),
          ")"));
    }
    map.push_back(sources);
  }
  return map;
}

Eigen::Matrix3Xd MapKeypoints(const Eigen::Matrix3Xd& keypoints,
                              const std::vector<std::vector<int>>& map) {
  Eigen::Matrix3Xd joints(3, map.size());
  for (size_t j = 0; j < map.size(); ++j) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    double confidence = std::numeric_limits<double>::infinity();
    for (int k : map[j]) {
      const Eigen::Vector3d keypoint = keypoints.col(k);
      const bool detected = std::isfinite(keypoint.x()) && keypoint.z() > 0.0;
      confidence = detected ? std::min(confidence, keypoint.z()) : 0.0;
      sum += keypoint.head<2>();
    }
    if (confidence > 0.0 && std::isfinite(confidence)) {
      joints.col(j) << sum / map[j].size(), confidence;
    } else {
      joints.col(j) << kNaN, kNaN, 0.0;
    }
  }
  return joints;
}

absl::StatusOr<std::vector<std::optional<Eigen::Matrix3Xd>>> ReadGroundTruthCsv(
    const std::string& path, const Skeleton& skeleton) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  std::string line;
  if (!std::getline(in, line)) return absl::InvalidArgumentError(absl::StrCat(path, ": empty"));
  const char separator = line.find('\t') != std::string::npos ? '\t' : ',';
  const std::vector<std::string> header =
      absl::StrSplit(absl::StripAsciiWhitespace(line), separator);
  if (header.empty() || header[0] != "frame") {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ":1: expected the header frame,<joint>_x,<joint>_y,<joint>_z,..."));
  }
  // column → (joint, axis).
  std::vector<std::pair<int, int>> columns(header.size(), {-1, -1});
  std::vector<int> found(skeleton.num_joints() * 3, 0);
  for (size_t c = 1; c < header.size(); ++c) {
    const std::string& name = header[c];
    const size_t underscore = name.rfind('_');
    const std::string axis = underscore == std::string::npos ? "" : name.substr(underscore + 1);
    const int joint =
        underscore == std::string::npos ? -1 : skeleton.JointIndex(name.substr(0, underscore));
    const int a = axis == "x" ? 0 : axis == "y" ? 1 : axis == "z" ? 2 : -1;
    if (joint < 0 || a < 0) {
      return absl::InvalidArgumentError(absl::StrCat(
          path, ":1: column ", c + 1, " '", name, "': expected <joint>_x|y|z with a joint of '",
          skeleton.name, "' (", absl::StrJoin(skeleton.joint_names, ", "), ")"));
    }
    columns[c] = {joint, a};
    ++found[joint * 3 + a];
  }
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    for (int a = 0; a < 3; ++a) {
      if (found[j * 3 + a] != 1) {
        return absl::InvalidArgumentError(absl::StrCat(path, ":1: expected one column ",
                                                       skeleton.joint_names[j], "_", std::string(1, "xyz"[a]),
                                                       ", found ", found[j * 3 + a]));
      }
    }
  }
  std::vector<std::optional<Eigen::Matrix3Xd>> frames;
  for (int number = 2; std::getline(in, line); ++number) {
    if (absl::StripAsciiWhitespace(line).empty()) continue;
    const std::vector<std::string> cells =
        absl::StrSplit(absl::StripTrailingAsciiWhitespace(line), separator);
    if (cells.size() != header.size()) {
      return absl::InvalidArgumentError(absl::StrCat(path, ":", number, ": expected ",
                                                     header.size(), " cells, found ", cells.size()));
    }
    int64_t frame = 0;
    if (!absl::SimpleAtoi(cells[0], &frame) || frame < 0 || frame > 10000000) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ":", number, ": frame: expected a frame number, found '", cells[0], "'"));
    }
    Eigen::Matrix3Xd joints(3, skeleton.num_joints());
    bool complete = true;
    for (size_t c = 1; c < cells.size(); ++c) {
      double value = kNaN;
      const absl::string_view cell = absl::StripAsciiWhitespace(cells[c]);
      if (!cell.empty() && !absl::SimpleAtod(cell, &value)) {
        return absl::InvalidArgumentError(absl::StrCat(path, ":", number, ": column ", c + 1,
                                                       " '", header[c], "': expected a number, found '",
                                                       cells[c], "'"));
      }
      complete = complete && std::isfinite(value);
      joints(columns[c].second, columns[c].first) = value;
    }
    if (frames.size() <= static_cast<size_t>(frame)) frames.resize(frame + 1);
    if (complete) frames[frame] = joints;
  }
  return frames;
}

absl::StatusOr<std::vector<std::optional<Eigen::Matrix3Xd>>> ReadGroundTruthTrc(
    const std::string& path, const Skeleton& skeleton) {
  std::ifstream in(path);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  std::vector<std::string> header(5);
  for (std::string& line : header) {
    if (!std::getline(in, line)) {
      return absl::InvalidArgumentError(absl::StrCat(path, ": expected 5 header lines"));
    }
    line = std::string(absl::StripTrailingAsciiWhitespace(line));
  }
  const std::vector<std::string> keys = absl::StrSplit(header[1], '\t');
  const std::vector<std::string> values = absl::StrSplit(header[2], '\t');
  double scale = 0.0;
  for (size_t i = 0; i < keys.size() && i < values.size(); ++i) {
    if (keys[i] != "Units") continue;
    scale = values[i] == "mm" ? 1.0 : values[i] == "cm" ? 10.0 : values[i] == "m" ? 1000.0 : 0.0;
  }
  if (scale == 0.0) {
    return absl::InvalidArgumentError(
        absl::StrCat(path, ":3: Units: expected mm, cm or m (line 2 names the columns)"));
  }
  // Line 4: Frame#, Time, then each marker name followed by two empty cells.
  const std::vector<std::string> names = absl::StrSplit(header[3], '\t');
  std::vector<int> column(skeleton.num_joints(), -1);
  for (size_t c = 2; c < names.size(); ++c) {
    const int joint = skeleton.JointIndex(names[c]);
    if (joint >= 0) column[joint] = static_cast<int>(c);
  }
  for (int j = 0; j < skeleton.num_joints(); ++j) {
    if (column[j] < 0) {
      return absl::InvalidArgumentError(absl::StrCat(path, ":4: no marker named '",
                                                     skeleton.joint_names[j], "' (a joint of '",
                                                     skeleton.name, "')"));
    }
  }
  std::vector<std::optional<Eigen::Matrix3Xd>> frames;
  std::string line;
  for (int number = 6; std::getline(in, line); ++number) {
    if (absl::StripAsciiWhitespace(line).empty()) continue;
    const std::vector<std::string> cells =
        absl::StrSplit(absl::StripTrailingAsciiWhitespace(line), '\t');
    int64_t frame = 0;
    if (!absl::SimpleAtoi(cells[0], &frame) || frame < 1 || frame > 10000000) {
      return absl::InvalidArgumentError(
          absl::StrCat(path, ":", number, ": Frame#: expected a number >= 1, found '", cells[0], "'"));
    }
    Eigen::Matrix3Xd joints(3, skeleton.num_joints());
    bool complete = true;
    for (int j = 0; j < skeleton.num_joints(); ++j) {
      double xyz[3] = {kNaN, kNaN, kNaN};
      for (int a = 0; a < 3; ++a) {
        const size_t c = column[j] + a;
        if (c < cells.size() && !absl::StripAsciiWhitespace(cells[c]).empty() &&
            !absl::SimpleAtod(absl::StripAsciiWhitespace(cells[c]), &xyz[a])) {
          return absl::InvalidArgumentError(absl::StrCat(path, ":", number, ": marker '",
                                                         skeleton.joint_names[j],
                                                         "': expected a number, found '",
                                                         cells[c], "'"));
        }
      }
      joints.col(j) = scale * Eigen::Vector3d(xyz[0], -xyz[2], xyz[1]);
      complete = complete && joints.col(j).allFinite();
    }
    if (frames.size() < static_cast<size_t>(frame)) frames.resize(frame);
    if (complete) frames[frame - 1] = joints;
  }
  return frames;
}

}  // namespace orpose
