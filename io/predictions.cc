#include "io/predictions.h"

#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "core/status_macros.h"
#include "io/config.h"
#include "io/hdf5_util.h"

namespace orpose {
namespace {

// The layout is documented in docs/dataset_format.md ("Predictions file").
constexpr char kFormatName[] = "orpose-predictions";
constexpr char kJointNames[] = "/joint_names";
constexpr char kStageNames[] = "/stage_names";
constexpr char kJoints[] = "/joints_mm";
constexpr char kConfidence[] = "/confidence";
constexpr char kGroundTruth[] = "/ground_truth_mm";
constexpr char kFrameIndex[] = "/frames/frame_index";
constexpr char kSequenceId[] = "/frames/sequence_id";
constexpr char kSubjectId[] = "/frames/subject_id";
constexpr char kActionId[] = "/frames/action_id";
constexpr char kFrameInSequence[] = "/frames/frame_in_sequence";
constexpr char kSequences[] = "/labels/sequences";
constexpr char kSubjects[] = "/labels/subjects";
constexpr char kActions[] = "/labels/actions";

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using hdf5::CreateGroup;
using hdf5::Handle;
using hdf5::Hdf5Failure;
using hdf5::Invalid;
using hdf5::LabelTable;
using hdf5::ScopedHdf5Silence;
using hdf5::TakeHdf5Error;
using hdf5::WriteArray;
using hdf5::WriteStringDataset;

// ----- Writing.

absl::Status WriteFile(const Predictions& p, hid_t file, const std::string& path) {
  ORPOSE_RETURN_IF_ERROR(
      hdf5::WriteStringAttribute(file, "format", kFormatName, path, "/ (attribute format)"));
  ORPOSE_RETURN_IF_ERROR(hdf5::WriteIntAttribute(file, "format_version", kPredictionsFormatVersion,
                                                 path, "/ (attribute format_version)"));
  ORPOSE_RETURN_IF_ERROR(
      hdf5::WriteStringAttribute(file, "dataset", p.dataset_path, path, "/ (attribute dataset)"));
  for (const char* group : {"/frames", "/labels"}) {
    ORPOSE_RETURN_IF_ERROR(CreateGroup(file, group, path));
  }
  ORPOSE_RETURN_IF_ERROR(WriteStringDataset(file, kJointNames, p.joint_names, path));
  ORPOSE_RETURN_IF_ERROR(WriteStringDataset(file, kStageNames, p.stage_names, path));
  const hsize_t stages = p.stage_names.size(), frames = p.num_frames(),
                joints = p.joint_names.size();
  // 3 × J column-major storage is row-major [J][3].
  std::vector<double> joints_mm, confidence;
  joints_mm.reserve(stages * frames * joints * 3);
  confidence.reserve(stages * frames * joints);
  for (hsize_t s = 0; s < stages; ++s) {
    for (hsize_t f = 0; f < frames; ++f) {
      const Eigen::Matrix3Xd& pose = p.joints_mm[s][f];
      joints_mm.insert(joints_mm.end(), pose.data(), pose.data() + pose.size());
      const Eigen::VectorXd& c = p.confidence[s][f];
      confidence.insert(confidence.end(), c.data(), c.data() + c.size());
    }
  }
  ORPOSE_RETURN_IF_ERROR(WriteArray(file, kJoints, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                                    {stages, frames, joints, 3}, joints_mm.data(), path));
  ORPOSE_RETURN_IF_ERROR(WriteArray(file, kConfidence, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                                    {stages, frames, joints}, confidence.data(), path));
  if (p.ground_truth_mm.has_value()) {
    std::vector<double> truth;
    for (const Eigen::Matrix3Xd& pose : *p.ground_truth_mm) {
      truth.insert(truth.end(), pose.data(), pose.data() + pose.size());
    }
    ORPOSE_RETURN_IF_ERROR(WriteArray(file, kGroundTruth, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                                      {frames, joints, 3}, truth.data(), path));
  }
  LabelTable sequences, subjects, actions;
  std::vector<int32_t> sequence_ids, subject_ids, action_ids;
  std::vector<int64_t> frame_in_sequence;
  for (const FrameInfo& info : p.frame_info) {
    sequence_ids.push_back(sequences.Id(info.sequence));
    subject_ids.push_back(subjects.Id(info.subject));
    action_ids.push_back(actions.Id(info.action));
    frame_in_sequence.push_back(info.frame_in_sequence);
  }
  ORPOSE_RETURN_IF_ERROR(WriteArray(file, kFrameIndex, H5T_STD_I64LE, H5T_NATIVE_INT64, {frames},
                                    p.frame_index.data(), path));
  ORPOSE_RETURN_IF_ERROR(WriteArray(file, kSequenceId, H5T_STD_I32LE, H5T_NATIVE_INT32, {frames},
                                    sequence_ids.data(), path));
  ORPOSE_RETURN_IF_ERROR(WriteArray(file, kSubjectId, H5T_STD_I32LE, H5T_NATIVE_INT32, {frames},
                                    subject_ids.data(), path));
  ORPOSE_RETURN_IF_ERROR(WriteArray(file, kActionId, H5T_STD_I32LE, H5T_NATIVE_INT32, {frames},
                                    action_ids.data(), path));
  ORPOSE_RETURN_IF_ERROR(WriteArray(file, kFrameInSequence, H5T_STD_I64LE, H5T_NATIVE_INT64,
                                    {frames}, frame_in_sequence.data(), path));
  ORPOSE_RETURN_IF_ERROR(WriteStringDataset(file, kSequences, sequences.names, path));
  ORPOSE_RETURN_IF_ERROR(WriteStringDataset(file, kSubjects, subjects.names, path));
  ORPOSE_RETURN_IF_ERROR(WriteStringDataset(file, kActions, actions.names, path));
  return absl::OkStatus();
}

// ----- Reading.

class FileReader {
 public:
  FileReader(hid_t file, const std::string& path) : file_(file), path_(path) {}

  // Opens `field`, a dataset of `type_class` whose shape must equal `expected`
  // (-1 = any), and returns its shape.
  absl::StatusOr<std::vector<hsize_t>> Shape(const char* field, H5T_class_t type_class,
                                             const std::vector<int64_t>& expected,
                                             Handle* dataset) const {
    if (!Exists(field)) return Invalid(path_, field, "missing dataset");
    *dataset = Handle(H5Dopen2(file_, field, H5P_DEFAULT), H5Dclose);
    if (!dataset->valid()) return Invalid(path_, field, "not a dataset");
    Handle type(H5Dget_type(dataset->get()), H5Tclose);
    if (H5Tget_class(type.get()) != type_class) {
      return Invalid(path_, field,
                     type_class == H5T_FLOAT     ? "expected a floating-point dataset"
                     : type_class == H5T_INTEGER ? "expected an integer dataset"
                                                 : "expected a string dataset");
    }
    Handle space(H5Dget_space(dataset->get()), H5Sclose);
    const std::vector<hsize_t> dims = hdf5::SpaceDims(space.get());
    bool matches = dims.size() == expected.size();
    for (size_t i = 0; matches && i < dims.size(); ++i) {
      matches = expected[i] < 0 || dims[i] == static_cast<hsize_t>(expected[i]);
    }
    if (!matches) {
      std::vector<std::string> want;
      for (int64_t e : expected) want.push_back(e < 0 ? "*" : absl::StrCat(e));
      return Invalid(path_, field,
                     absl::StrCat("expected shape [", absl::StrJoin(want, ","), "], found [",
                                  absl::StrJoin(dims, ","), "]"));
    }
    return dims;
  }

  template <typename T>
  absl::StatusOr<std::vector<T>> Array(const char* field, H5T_class_t type_class, hid_t mem_type,
                                       const std::vector<int64_t>& expected) {
    Handle dataset;
    ORPOSE_ASSIGN_OR_RETURN(const std::vector<hsize_t> dims,
                            Shape(field, type_class, expected, &dataset));
    const size_t elements = hdf5::Product(dims);
    std::vector<T> values(elements);
    if (elements > 0 &&
        H5Dread(dataset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0) {
      return Hdf5Failure(path_, field, "reading");
    }
    return values;
  }

  absl::StatusOr<std::vector<std::string>> Strings(const char* field, int64_t expected) {
    Handle dataset;
    ORPOSE_RETURN_IF_ERROR(Shape(field, H5T_STRING, {expected}, &dataset).status());
    Handle file_type(H5Dget_type(dataset.get()), H5Tclose);
    if (H5Tis_variable_str(file_type.get()) <= 0) {
      return Invalid(path_, field, "expected variable-length strings");
    }
    Handle space(H5Dget_space(dataset.get()), H5Sclose);
    const hid_t id = dataset.get();
    return hdf5::ReadStringsWith(
        id, file_type.get(), space.get(),
        [id](hid_t mem_type, void* buffer) {
          return H5Dread(id, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
        },
        path_, field);
  }

  absl::StatusOr<std::string> StringAttribute(const char* name) {
    const std::string field = absl::StrCat("/ (attribute ", name, ")");
    if (H5Aexists(file_, name) <= 0) return Invalid(path_, field, "missing");
    Handle attribute(H5Aopen(file_, name, H5P_DEFAULT), H5Aclose);
    Handle file_type(H5Aget_type(attribute.get()), H5Tclose);
    if (H5Tget_class(file_type.get()) != H5T_STRING || H5Tis_variable_str(file_type.get()) <= 0) {
      return Invalid(path_, field, "expected a variable-length string");
    }
    Handle space(H5Aget_space(attribute.get()), H5Sclose);
    const hid_t id = attribute.get();
    ORPOSE_ASSIGN_OR_RETURN(
        const std::vector<std::string> strings,
        hdf5::ReadStringsWith(
            id, file_type.get(), space.get(),
            [id](hid_t mem_type, void* buffer) { return H5Aread(id, mem_type, buffer); }, path_,
            field));
    return strings.empty() ? std::string() : strings[0];
  }

  absl::StatusOr<int64_t> IntAttribute(const char* name) {
    const std::string field = absl::StrCat("/ (attribute ", name, ")");
    if (H5Aexists(file_, name) <= 0) return Invalid(path_, field, "missing");
    Handle attribute(H5Aopen(file_, name, H5P_DEFAULT), H5Aclose);
    Handle file_type(H5Aget_type(attribute.get()), H5Tclose);
    if (H5Tget_class(file_type.get()) != H5T_INTEGER) {
      return Invalid(path_, field, "expected an integer");
    }
    int64_t value = 0;
    if (H5Aread(attribute.get(), H5T_NATIVE_INT64, &value) < 0) {
      return Hdf5Failure(path_, field, "reading");
    }
    return value;
  }

  bool Exists(const std::string& field) const { return hdf5::LinkExists(file_, field); }

 private:
  hid_t file_;
  const std::string& path_;
};

absl::StatusOr<std::vector<std::string>> ReadLabels(FileReader& reader, const char* id_field,
                                                    const char* table_field, int64_t frames,
                                                    const std::string& path) {
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<std::string> table, reader.Strings(table_field, -1));
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<int32_t> ids,
                          reader.Array<int32_t>(id_field, H5T_INTEGER, H5T_NATIVE_INT32, {frames}));
  std::vector<std::string> labels;
  for (int64_t f = 0; f < frames; ++f) {
    if (ids[f] < 0 || ids[f] >= static_cast<int64_t>(table.size())) {
      return Invalid(path, id_field,
                     absl::StrCat("frame ", f, ": index ", ids[f], " outside ", table_field));
    }
    labels.push_back(table[ids[f]]);
  }
  return labels;
}

}  // namespace

absl::StatusOr<std::unique_ptr<PredictionsWriter>> PredictionsWriter::Create(
    const std::string& path, const std::vector<std::string>& joint_names,
    const std::vector<std::string>& stage_names, int64_t num_frames) {
  if (joint_names.empty()) return Invalid(path, kJointNames, "no joints");
  std::set<std::string> seen;
  for (const std::string& name : joint_names) {
    if (name.empty() || !seen.insert(name).second) {
      return Invalid(path, kJointNames, absl::StrCat("empty or duplicate joint name '", name, "'"));
    }
  }
  for (const std::string& name : stage_names) {
    if (name.empty()) return Invalid(path, kStageNames, "empty stage name");
  }
  if (num_frames < 0) {
    return Invalid(path, kFrameIndex, absl::StrCat("negative frame count ", num_frames));
  }
  Predictions p;
  p.joint_names = joint_names;
  p.stage_names = stage_names;
  const int joints = joint_names.size();
  p.frame_index.assign(num_frames, -1);
  p.frame_info.assign(num_frames, FrameInfo());
  p.joints_mm.assign(
      stage_names.size(),
      std::vector<Eigen::Matrix3Xd>(num_frames, Eigen::Matrix3Xd::Constant(3, joints, kNaN)));
  p.confidence.assign(stage_names.size(), std::vector<Eigen::VectorXd>(
                                              num_frames, Eigen::VectorXd::Constant(joints, kNaN)));
  return std::unique_ptr<PredictionsWriter>(new PredictionsWriter(path, std::move(p)));
}

absl::Status PredictionsWriter::CheckRow(int64_t row) const {
  if (closed_) return absl::FailedPreconditionError(absl::StrCat(path_, ": writer closed"));
  if (row < 0 || row >= predictions_.num_frames()) {
    return absl::OutOfRangeError(
        absl::StrCat(path_, ": row ", row, " outside [0, ", predictions_.num_frames(), ")"));
  }
  return absl::OkStatus();
}

absl::Status PredictionsWriter::SetFrame(int64_t row, int64_t dataset_frame,
                                         const FrameInfo& info) {
  ORPOSE_RETURN_IF_ERROR(CheckRow(row));
  predictions_.frame_index[row] = dataset_frame;
  predictions_.frame_info[row] = info;
  return absl::OkStatus();
}

absl::Status PredictionsWriter::Set(int64_t row, int stage, const Eigen::Matrix3Xd& joints_mm,
                                    const Eigen::VectorXd& confidence) {
  ORPOSE_RETURN_IF_ERROR(CheckRow(row));
  if (stage < 0 || stage >= static_cast<int>(predictions_.stage_names.size())) {
    return absl::OutOfRangeError(absl::StrCat(path_, ": stage ", stage, " outside [0, ",
                                              predictions_.stage_names.size(), ")"));
  }
  const int64_t joints = predictions_.joint_names.size();
  if (joints_mm.cols() != joints || confidence.size() != joints) {
    return Invalid(path_, kJoints,
                   absl::StrCat("row ", row, " stage ", stage, ": expected ", joints,
                                " joints and confidences, found ", joints_mm.cols(), " and ",
                                confidence.size()));
  }
  predictions_.joints_mm[stage][row] = joints_mm;
  predictions_.confidence[stage][row] = confidence;
  return absl::OkStatus();
}

absl::Status PredictionsWriter::SetGroundTruth(int64_t row, const Eigen::Matrix3Xd& joints_mm) {
  ORPOSE_RETURN_IF_ERROR(CheckRow(row));
  const int64_t joints = predictions_.joint_names.size();
  if (joints_mm.cols() != joints) {
    return Invalid(
        path_, kGroundTruth,
        absl::StrCat("row ", row, ": expected ", joints, " joints, found ", joints_mm.cols()));
  }
  if (!predictions_.ground_truth_mm.has_value()) {
    predictions_.ground_truth_mm.emplace(predictions_.num_frames(),
                                         Eigen::Matrix3Xd::Constant(3, joints, kNaN));
  }
  (*predictions_.ground_truth_mm)[row] = joints_mm;
  return absl::OkStatus();
}

absl::Status PredictionsWriter::Close() {
  if (closed_) return absl::FailedPreconditionError(absl::StrCat(path_, ": writer closed"));
  ScopedHdf5Silence silence;
  // The file is built in memory (the core driver without a backing store) and its image
  // written out by WriteTextFileAtomically: HDF5 itself never meets a full disk, whose failed
  // close would leave it a file it crashes on at exit.
  std::string image;
  {
    Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    if (!access.valid() || H5Pset_fapl_core(access.get(), 1 << 20, /*backing_store=*/0) < 0) {
      return Hdf5Failure(path_, "/", "setting up the in-memory file");
    }
    Handle file(H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, access.get()), H5Fclose);
    if (!file.valid()) return Hdf5Failure(path_, "/", "creating the in-memory file");
    ORPOSE_RETURN_IF_ERROR(WriteFile(predictions_, file.get(), path_));
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) {
      return Hdf5Failure(path_, "/", "flushing the in-memory file");
    }
    const ssize_t size = H5Fget_file_image(file.get(), nullptr, 0);
    if (size > 0) image.resize(static_cast<std::size_t>(size));
    if (size <= 0 || H5Fget_file_image(file.get(), image.data(), image.size()) != size) {
      return Hdf5Failure(path_, "/", "taking the file image");
    }
    if (file.Reset() < 0) return Hdf5Failure(path_, "/", "closing the in-memory file");
  }
  ORPOSE_RETURN_IF_ERROR(WriteTextFileAtomically(path_, image));
  closed_ = true;
  return absl::OkStatus();
}

absl::StatusOr<Predictions> ReadPredictionsFile(const std::string& path) {
  ScopedHdf5Silence silence;
  struct stat info;
  if (stat(path.c_str(), &info) != 0) {
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  }
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    return absl::InvalidArgumentError(absl::StrCat(path, ": not an HDF5 file"));
  }
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) {
    return absl::DataLossError(absl::StrCat(
        path, ": cannot open the HDF5 file: truncated or corrupt (", TakeHdf5Error(), ")"));
  }
  FileReader reader(file.get(), path);
  ORPOSE_ASSIGN_OR_RETURN(const std::string format, reader.StringAttribute("format"));
  if (format != kFormatName) {
    return Invalid(path, "/ (attribute format)",
                   absl::StrCat("expected '", kFormatName, "', found '", format, "'"));
  }
  ORPOSE_ASSIGN_OR_RETURN(const int64_t version, reader.IntAttribute("format_version"));
  if (version != kPredictionsFormatVersion) {
    return Invalid(path, "/ (attribute format_version)",
                   absl::StrCat("expected ", kPredictionsFormatVersion, ", found ", version));
  }
  Predictions p;
  ORPOSE_ASSIGN_OR_RETURN(p.dataset_path, reader.StringAttribute("dataset"));
  ORPOSE_ASSIGN_OR_RETURN(p.joint_names, reader.Strings(kJointNames, -1));
  ORPOSE_ASSIGN_OR_RETURN(p.stage_names, reader.Strings(kStageNames, -1));
  const int64_t stages = p.stage_names.size(), joints = p.joint_names.size();
  ORPOSE_ASSIGN_OR_RETURN(p.frame_index,
                          reader.Array<int64_t>(kFrameIndex, H5T_INTEGER, H5T_NATIVE_INT64, {-1}));
  const int64_t frames = p.frame_index.size();
  ORPOSE_ASSIGN_OR_RETURN(
      const std::vector<double> joints_mm,
      reader.Array<double>(kJoints, H5T_FLOAT, H5T_NATIVE_DOUBLE, {stages, frames, joints, 3}));
  ORPOSE_ASSIGN_OR_RETURN(
      const std::vector<double> confidence,
      reader.Array<double>(kConfidence, H5T_FLOAT, H5T_NATIVE_DOUBLE, {stages, frames, joints}));
  p.joints_mm.resize(stages);
  p.confidence.resize(stages);
  for (int64_t s = 0; s < stages; ++s) {
    for (int64_t f = 0; f < frames; ++f) {
      const size_t row = s * frames + f;
      p.joints_mm[s].push_back(
          Eigen::Map<const Eigen::Matrix3Xd>(joints_mm.data() + row * joints * 3, 3, joints));
      p.confidence[s].push_back(
          Eigen::Map<const Eigen::VectorXd>(confidence.data() + row * joints, joints));
    }
  }
  if (reader.Exists(kGroundTruth)) {
    ORPOSE_ASSIGN_OR_RETURN(
        const std::vector<double> truth,
        reader.Array<double>(kGroundTruth, H5T_FLOAT, H5T_NATIVE_DOUBLE, {frames, joints, 3}));
    p.ground_truth_mm.emplace();
    for (int64_t f = 0; f < frames; ++f) {
      p.ground_truth_mm->push_back(
          Eigen::Map<const Eigen::Matrix3Xd>(truth.data() + f * joints * 3, 3, joints));
    }
  }
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<std::string> sequences,
                          ReadLabels(reader, kSequenceId, kSequences, frames, path));
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<std::string> subjects,
                          ReadLabels(reader, kSubjectId, kSubjects, frames, path));
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<std::string> actions,
                          ReadLabels(reader, kActionId, kActions, frames, path));
  ORPOSE_ASSIGN_OR_RETURN(
      const std::vector<int64_t> frame_in_sequence,
      reader.Array<int64_t>(kFrameInSequence, H5T_INTEGER, H5T_NATIVE_INT64, {frames}));
  for (int64_t f = 0; f < frames; ++f) {
    p.frame_info.push_back({sequences[f], subjects[f], actions[f], frame_in_sequence[f]});
  }
  return p;
}

}  // namespace orpose
