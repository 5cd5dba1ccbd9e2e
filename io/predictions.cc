#include "io/predictions.h"

#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <algorithm>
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
using hdf5::WriteStringDataset;

// A chunked dataset of `dims` whose unwritten elements read as `fill`; chunks of
// kPredictionsBlockRows along dimension `row_dim`.
absl::Status CreateChunked(hid_t file, const char* field, hid_t file_type, hid_t mem_type,
                           const std::vector<hsize_t>& dims, int row_dim, const void* fill,
                           const std::string& path) {
  std::vector<hsize_t> chunk = dims;
  for (int d = 0; d < row_dim; ++d) chunk[d] = 1;
  chunk[row_dim] = std::clamp<hsize_t>(dims[row_dim], 1, kPredictionsBlockRows);
  for (hsize_t& c : chunk) c = std::max<hsize_t>(c, 1);
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle create(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (!space.valid() || !create.valid() ||
      H5Pset_chunk(create.get(), static_cast<int>(chunk.size()), chunk.data()) < 0 ||
      H5Pset_fill_value(create.get(), mem_type, fill) < 0) {
    return Hdf5Failure(path, field, "setting up the dataset");
  }
  Handle dataset(H5Dcreate2(file, field, file_type, space.get(), H5P_DEFAULT, create.get(),
                            H5P_DEFAULT),
                 H5Dclose);
  if (!dataset.valid()) return Hdf5Failure(path, field, "creating");
  return absl::OkStatus();
}

// Writes `data` (row-major) into the box of `field` starting at `start` with sizes `count`.
absl::Status WriteBox(hid_t file, const char* field, hid_t mem_type,
                      const std::vector<hsize_t>& start, const std::vector<hsize_t>& count,
                      const void* data, const std::string& path) {
  if (hdf5::Product(count) == 0) return absl::OkStatus();
  Handle dataset(H5Dopen2(file, field, H5P_DEFAULT), H5Dclose);
  Handle file_space(dataset.valid() ? H5Dget_space(dataset.get()) : -1, H5Sclose);
  Handle memory_space(H5Screate_simple(static_cast<int>(count.size()), count.data(), nullptr),
                      H5Sclose);
  if (!file_space.valid() || !memory_space.valid() ||
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                          nullptr) < 0 ||
      H5Dwrite(dataset.get(), mem_type, memory_space.get(), file_space.get(), H5P_DEFAULT,
               data) < 0) {
    return Hdf5Failure(path, field, "writing");
  }
  return absl::OkStatus();
}

// ----- Reading.

class FileReader {
 public:
  FileReader(hid_t file, const std::string& path) : file_(file), path_(path) {}
  FileReader(const FileReader&) = delete;
  FileReader& operator=(const FileReader&) = delete;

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

  // Elements [begin, begin + count) along dimension `row_dim` (all of the others), row-major.
  template <typename T>
  absl::StatusOr<std::vector<T>> Rows(const char* field, H5T_class_t type_class, hid_t mem_type,
                                      const std::vector<int64_t>& expected, int row_dim,
                                      int64_t begin, int64_t count) {
    Handle dataset;
    ORPOSE_ASSIGN_OR_RETURN(std::vector<hsize_t> dims,
                            Shape(field, type_class, expected, &dataset));
    if (begin < 0 || count < 0 || static_cast<hsize_t>(begin + count) > dims[row_dim]) {
      return absl::OutOfRangeError(absl::StrCat(path_, ": ", field, ": rows [", begin, ", ",
                                                begin + count, ") outside [0, ", dims[row_dim],
                                                ")"));
    }
    std::vector<hsize_t> start(dims.size(), 0);
    start[row_dim] = begin;
    dims[row_dim] = count;
    std::vector<T> values(hdf5::Product(dims));
    if (values.empty()) return values;
    Handle file_space(H5Dget_space(dataset.get()), H5Sclose);
    Handle memory_space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                        H5Sclose);
    if (H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, dims.data(),
                            nullptr) < 0 ||
        H5Dread(dataset.get(), mem_type, memory_space.get(), file_space.get(), H5P_DEFAULT,
                values.data()) < 0) {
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

// The labels of rows [begin, begin + count): ids in `id_field` into `table`.
absl::StatusOr<std::vector<std::string>> ReadLabels(FileReader& reader, const char* id_field,
                                                    const std::vector<std::string>& table,
                                                    const char* table_field, int64_t frames,
                                                    int64_t begin, int64_t count,
                                                    const std::string& path) {
  ORPOSE_ASSIGN_OR_RETURN(
      const std::vector<int32_t> ids,
      reader.Rows<int32_t>(id_field, H5T_INTEGER, H5T_NATIVE_INT32, {frames}, 0, begin, count));
  std::vector<std::string> labels;
  for (int64_t f = 0; f < count; ++f) {
    if (ids[f] < 0 || ids[f] >= static_cast<int64_t>(table.size())) {
      return Invalid(path, id_field,
                     absl::StrCat("frame ", begin + f, ": index ", ids[f], " outside ",
                                  table_field));
    }
    labels.push_back(table[ids[f]]);
  }
  return labels;
}

}  // namespace

// The rows of the open block, and the label tables of every row so far.
struct PredictionsWriter::Block {
  std::vector<int64_t> frame_index;
  std::vector<FrameInfo> info;
  std::vector<std::vector<double>> joints, confidence;  // [stage]: row-major [row][J][3], [row][J]
  std::vector<double> truth;                            // [row][J][3]
  LabelTable sequences, subjects, actions;

  int64_t size() const { return static_cast<int64_t>(frame_index.size()); }
  // Appends an unset row.
  void AddRow(std::size_t joints_per_row) {
    frame_index.push_back(-1);
    info.emplace_back();
    for (std::vector<double>& stage : joints) stage.resize(stage.size() + 3 * joints_per_row, kNaN);
    for (std::vector<double>& stage : confidence) stage.resize(stage.size() + joints_per_row, kNaN);
    truth.resize(truth.size() + 3 * joints_per_row, kNaN);
  }
  void Clear() {
    frame_index.clear();
    info.clear();
    for (std::vector<double>& stage : joints) stage.clear();
    for (std::vector<double>& stage : confidence) stage.clear();
    truth.clear();
  }
};

PredictionsWriter::PredictionsWriter(std::string path, std::vector<std::string> joint_names,
                                     std::vector<std::string> stage_names, int64_t num_frames)
    : path_(std::move(path)),
      temp_path_(absl::StrCat(path_, ".tmp-", getpid())),
      joint_names_(std::move(joint_names)),
      stage_names_(std::move(stage_names)),
      num_frames_(num_frames),
      block_(std::make_unique<Block>()) {
  block_->joints.resize(stage_names_.size());
  block_->confidence.resize(stage_names_.size());
}

PredictionsWriter::~PredictionsWriter() {
  if (closed_ || failed_) return;
  ScopedHdf5Silence silence;
  hdf5::AbandonFile(file_.get());  // the file is deleted: its closes must not fail
  file_.Reset();
  std::remove(temp_path_.c_str());
}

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
  std::unique_ptr<PredictionsWriter> writer(
      new PredictionsWriter(path, joint_names, stage_names, num_frames));
  ORPOSE_RETURN_IF_ERROR(writer->CreateFile());
  return writer;
}

absl::Status PredictionsWriter::CreateFile() {
  ScopedHdf5Silence silence;
  file_ = Handle(H5Fcreate(temp_path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!file_.valid()) {
    failed_ = true;
    return absl::PermissionDeniedError(absl::StrCat(path_, ": cannot create ", temp_path_, " (",
                                                    TakeHdf5Error(), ")"));
  }
  const hid_t file = file_.get();
  const hsize_t stages = stage_names_.size(), frames = num_frames_, joints = joint_names_.size();
  // An upper estimate of the file: the arrays, the labels (64 bytes a row), the chunk
  // indexes and 1 MiB of metadata.
  const uint64_t bytes = 8 * frames * joints * (4 * stages + 3) + (28 + 64) * frames +
                         (frames / kPredictionsBlockRows + 1) * (2 * stages + 7) * 4096 +
                         (1 << 20);
  if (absl::Status reserved = hdf5::ReserveFileSpace(file, bytes, path_); !reserved.ok()) {
    return Fail(reserved);
  }
  const int64_t unset_index = -1, first_frame = 0;  // fill values of the int64 fields
  const int32_t zero = 0;                            // and of the int32 ones
  absl::Status status = absl::OkStatus();
  for (const char* group : {"/frames", "/labels"}) {
    if (status.ok()) status = CreateGroup(file, group, path_);
  }
  if (status.ok()) status = WriteStringDataset(file, kJointNames, joint_names_, path_);
  if (status.ok()) status = WriteStringDataset(file, kStageNames, stage_names_, path_);
  if (status.ok()) {
    status = CreateChunked(file, kJoints, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                           {stages, frames, joints, 3}, 1, &kNaN, path_);
  }
  if (status.ok()) {
    status = CreateChunked(file, kConfidence, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                           {stages, frames, joints}, 1, &kNaN, path_);
  }
  if (status.ok()) {
    status = CreateChunked(file, kFrameIndex, H5T_STD_I64LE, H5T_NATIVE_INT64, {frames}, 0,
                           &unset_index, path_);
  }
  for (const char* field : {kSequenceId, kSubjectId, kActionId}) {
    if (status.ok()) {
      status = CreateChunked(file, field, H5T_STD_I32LE, H5T_NATIVE_INT32, {frames}, 0, &zero,
                             path_);
    }
  }
  if (status.ok()) {
    status = CreateChunked(file, kFrameInSequence, H5T_STD_I64LE, H5T_NATIVE_INT64, {frames}, 0,
                           &first_frame, path_);
  }
  return status.ok() ? status : Fail(status);
}

absl::Status PredictionsWriter::Fail(absl::Status status) {
  if (!failed_) {
    ScopedHdf5Silence silence;
    hdf5::AbandonFile(file_.get());
    file_.Reset();
    std::remove(temp_path_.c_str());
    failed_ = true;
  }
  return status;
}

absl::Status PredictionsWriter::Open(int64_t row) {
  if (closed_) return absl::FailedPreconditionError(absl::StrCat(path_, ": writer closed"));
  if (failed_) {
    return absl::FailedPreconditionError(
        absl::StrCat(path_, ": an earlier write failed; the file cannot be completed"));
  }
  if (row < 0 || row >= num_frames_) {
    return absl::OutOfRangeError(
        absl::StrCat(path_, ": row ", row, " outside [0, ", num_frames_, ")"));
  }
  const int64_t open_row = block_begin_ + block_->size() - 1;
  if (row < open_row || row < block_begin_) {
    return absl::FailedPreconditionError(absl::StrCat(
        path_, ": row ", row, " after row ", open_row, "; rows are written in order"));
  }
  while (block_begin_ + block_->size() <= row) {
    if (block_->size() == kPredictionsBlockRows) ORPOSE_RETURN_IF_ERROR(WriteBlock());
    block_->AddRow(joint_names_.size());
  }
  return absl::OkStatus();
}

absl::Status PredictionsWriter::WriteBlock() {
  ScopedHdf5Silence silence;
  const hid_t file = file_.get();
  Block& block = *block_;
  const hsize_t begin = block_begin_, rows = block.size(), joints = joint_names_.size();
  absl::Status status = absl::OkStatus();
  for (hsize_t s = 0; status.ok() && s < stage_names_.size(); ++s) {
    status = WriteBox(file, kJoints, H5T_NATIVE_DOUBLE, {s, begin, 0, 0}, {1, rows, joints, 3},
                      block.joints[s].data(), path_);
    if (status.ok()) {
      status = WriteBox(file, kConfidence, H5T_NATIVE_DOUBLE, {s, begin, 0}, {1, rows, joints},
                        block.confidence[s].data(), path_);
    }
  }
  if (status.ok() && has_ground_truth_) {
    status = WriteBox(file, kGroundTruth, H5T_NATIVE_DOUBLE, {begin, 0, 0}, {rows, joints, 3},
                      block.truth.data(), path_);
  }
  std::vector<int32_t> sequence_ids, subject_ids, action_ids;
  std::vector<int64_t> frame_in_sequence;
  for (const FrameInfo& info : block.info) {
    sequence_ids.push_back(block.sequences.Id(info.sequence));
    subject_ids.push_back(block.subjects.Id(info.subject));
    action_ids.push_back(block.actions.Id(info.action));
    frame_in_sequence.push_back(info.frame_in_sequence);
  }
  if (status.ok()) {
    status = WriteBox(file, kFrameIndex, H5T_NATIVE_INT64, {begin}, {rows},
                      block.frame_index.data(), path_);
  }
  if (status.ok()) {
    status = WriteBox(file, kSequenceId, H5T_NATIVE_INT32, {begin}, {rows}, sequence_ids.data(),
                      path_);
  }
  if (status.ok()) {
    status = WriteBox(file, kSubjectId, H5T_NATIVE_INT32, {begin}, {rows}, subject_ids.data(),
                      path_);
  }
  if (status.ok()) {
    status = WriteBox(file, kActionId, H5T_NATIVE_INT32, {begin}, {rows}, action_ids.data(),
                      path_);
  }
  if (status.ok()) {
    status = WriteBox(file, kFrameInSequence, H5T_NATIVE_INT64, {begin}, {rows},
                      frame_in_sequence.data(), path_);
  }
  if (!status.ok()) return Fail(status);
  block_begin_ += block.size();
  block.Clear();
  return absl::OkStatus();
}

absl::Status PredictionsWriter::SetFrame(int64_t row, int64_t dataset_frame,
                                         const FrameInfo& info) {
  ORPOSE_RETURN_IF_ERROR(Open(row));
  block_->frame_index.back() = dataset_frame;
  block_->info.back() = info;
  return absl::OkStatus();
}

absl::Status PredictionsWriter::Set(int64_t row, int stage, const Eigen::Matrix3Xd& joints_mm,
                                    const Eigen::VectorXd& confidence) {
  if (stage < 0 || stage >= static_cast<int>(stage_names_.size())) {
    return absl::OutOfRangeError(absl::StrCat(path_, ": stage ", stage, " outside [0, ",
                                              stage_names_.size(), ")"));
  }
  const int64_t joints = joint_names_.size();
  if (joints_mm.cols() != joints || confidence.size() != joints) {
    return Invalid(path_, kJoints,
                   absl::StrCat("row ", row, " stage ", stage, ": expected ", joints,
                                " joints and confidences, found ", joints_mm.cols(), " and ",
                                confidence.size()));
  }
  ORPOSE_RETURN_IF_ERROR(Open(row));
  // 3 × J column-major storage is row-major [J][3].
  std::copy(joints_mm.data(), joints_mm.data() + 3 * joints,
            block_->joints[stage].end() - 3 * joints);
  std::copy(confidence.data(), confidence.data() + joints, block_->confidence[stage].end() - joints);
  return absl::OkStatus();
}

absl::Status PredictionsWriter::CreateGroundTruth() {
  ScopedHdf5Silence silence;
  const hsize_t frames = num_frames_, joints = joint_names_.size();
  const absl::Status status = CreateChunked(file_.get(), kGroundTruth, H5T_IEEE_F64LE,
                                            H5T_NATIVE_DOUBLE, {frames, joints, 3}, 0, &kNaN, path_);
  if (!status.ok()) return Fail(status);
  has_ground_truth_ = true;
  return absl::OkStatus();
}

absl::Status PredictionsWriter::SetGroundTruth(int64_t row, const Eigen::Matrix3Xd& joints_mm) {
  const int64_t joints = joint_names_.size();
  if (joints_mm.cols() != joints) {
    return Invalid(
        path_, kGroundTruth,
        absl::StrCat("row ", row, ": expected ", joints, " joints, found ", joints_mm.cols()));
  }
  ORPOSE_RETURN_IF_ERROR(Open(row));
  if (!has_ground_truth_) ORPOSE_RETURN_IF_ERROR(CreateGroundTruth());
  std::copy(joints_mm.data(), joints_mm.data() + 3 * joints, block_->truth.end() - 3 * joints);
  return absl::OkStatus();
}

absl::Status PredictionsWriter::Close() {
  if (num_frames_ > 0) ORPOSE_RETURN_IF_ERROR(Open(num_frames_ - 1));  // pads unset rows
  if (closed_ || failed_) return Open(0);  // the error
  ScopedHdf5Silence silence;
  ORPOSE_RETURN_IF_ERROR(WriteBlock());
  const hid_t file = file_.get();
  absl::Status status =
      hdf5::WriteStringAttribute(file, "format", kFormatName, path_, "/ (attribute format)");
  if (status.ok()) {
    status = hdf5::WriteIntAttribute(file, "format_version", kPredictionsFormatVersion, path_,
                                     "/ (attribute format_version)");
  }
  if (status.ok()) {
    status = hdf5::WriteStringAttribute(file, "dataset", dataset_path_, path_,
                                        "/ (attribute dataset)");
  }
  if (status.ok()) status = WriteStringDataset(file, kSequences, block_->sequences.names, path_);
  if (status.ok()) status = WriteStringDataset(file, kSubjects, block_->subjects.names, path_);
  if (status.ok()) status = WriteStringDataset(file, kActions, block_->actions.names, path_);
  if (status.ok() && H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) {
    status = Hdf5Failure(path_, temp_path_, "flushing");
  }
  haddr_t end = 0;  // of the file's content; the reserved space beyond is cut off
  if (status.ok() && H5Fget_eoa(file, &end) < 0) {
    status = Hdf5Failure(path_, temp_path_, "reading the end of the file");
  }
  if (!status.ok()) return Fail(status);
  if (file_.Reset() < 0) {
    failed_ = true;
    std::remove(temp_path_.c_str());
    return Hdf5Failure(path_, temp_path_, "closing");
  }
  if (::truncate(temp_path_.c_str(), static_cast<off_t>(end)) != 0) {
    const std::string reason = std::strerror(errno);
    failed_ = true;
    std::remove(temp_path_.c_str());
    return absl::DataLossError(absl::StrCat(path_, ": cannot truncate ", temp_path_, ": ", reason));
  }
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    failed_ = true;
    std::remove(temp_path_.c_str());
    return absl::PermissionDeniedError(
        absl::StrCat(path_, ": cannot rename ", temp_path_, " to it: ", reason));
  }
  closed_ = true;
  return absl::OkStatus();
}

PredictionsReader::~PredictionsReader() = default;

absl::StatusOr<std::unique_ptr<PredictionsReader>> PredictionsReader::Open(
    const std::string& path) {
  ScopedHdf5Silence silence;
  struct stat info;
  if (stat(path.c_str(), &info) != 0) {
    return absl::NotFoundError(absl::StrCat(path, ": no such file"));
  }
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    return absl::InvalidArgumentError(absl::StrCat(path, ": not an HDF5 file"));
  }
  std::unique_ptr<PredictionsReader> result(new PredictionsReader());
  result->path_ = path;
  result->file_ = Handle(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!result->file_.valid()) {
    return absl::DataLossError(absl::StrCat(
        path, ": cannot open the HDF5 file: truncated or corrupt (", TakeHdf5Error(), ")"));
  }
  FileReader reader(result->file_.get(), path);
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
  Predictions& p = result->header_;
  ORPOSE_ASSIGN_OR_RETURN(p.dataset_path, reader.StringAttribute("dataset"));
  ORPOSE_ASSIGN_OR_RETURN(p.joint_names, reader.Strings(kJointNames, -1));
  ORPOSE_ASSIGN_OR_RETURN(p.stage_names, reader.Strings(kStageNames, -1));
  Handle frame_index;
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<hsize_t> dims,
                          reader.Shape(kFrameIndex, H5T_INTEGER, {-1}, &frame_index));
  result->num_frames_ = static_cast<int64_t>(dims[0]);
  result->has_ground_truth_ = reader.Exists(kGroundTruth);
  ORPOSE_ASSIGN_OR_RETURN(result->sequences_, reader.Strings(kSequences, -1));
  ORPOSE_ASSIGN_OR_RETURN(result->subjects_, reader.Strings(kSubjects, -1));
  ORPOSE_ASSIGN_OR_RETURN(result->actions_, reader.Strings(kActions, -1));
  return result;
}

absl::StatusOr<Predictions> PredictionsReader::Read(int64_t begin, int64_t count) {
  ScopedHdf5Silence silence;
  FileReader reader(file_.get(), path_);
  Predictions p = header_;
  const int64_t stages = p.stage_names.size(), joints = p.joint_names.size();
  const int64_t frames = num_frames_;
  ORPOSE_ASSIGN_OR_RETURN(p.frame_index, reader.Rows<int64_t>(kFrameIndex, H5T_INTEGER,
                                                              H5T_NATIVE_INT64, {frames}, 0,
                                                              begin, count));
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<double> joints_mm,
                          reader.Rows<double>(kJoints, H5T_FLOAT, H5T_NATIVE_DOUBLE,
                                              {stages, frames, joints, 3}, 1, begin, count));
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<double> confidence,
                          reader.Rows<double>(kConfidence, H5T_FLOAT, H5T_NATIVE_DOUBLE,
                                              {stages, frames, joints}, 1, begin, count));
  p.joints_mm.resize(stages);
  p.confidence.resize(stages);
  for (int64_t s = 0; s < stages; ++s) {
    for (int64_t f = 0; f < count; ++f) {
      const size_t row = s * count + f;
      p.joints_mm[s].push_back(
          Eigen::Map<const Eigen::Matrix3Xd>(joints_mm.data() + row * joints * 3, 3, joints));
      p.confidence[s].push_back(
          Eigen::Map<const Eigen::VectorXd>(confidence.data() + row * joints, joints));
    }
  }
  if (has_ground_truth_) {
    ORPOSE_ASSIGN_OR_RETURN(const std::vector<double> truth,
                            reader.Rows<double>(kGroundTruth, H5T_FLOAT, H5T_NATIVE_DOUBLE,
                                                {frames, joints, 3}, 0, begin, count));
    p.ground_truth_mm.emplace();
    for (int64_t f = 0; f < count; ++f) {
      p.ground_truth_mm->push_back(
          Eigen::Map<const Eigen::Matrix3Xd>(truth.data() + f * joints * 3, 3, joints));
    }
  }
  ORPOSE_ASSIGN_OR_RETURN(
      const std::vector<std::string> sequences,
      ReadLabels(reader, kSequenceId, sequences_, kSequences, frames, begin, count, path_));
  ORPOSE_ASSIGN_OR_RETURN(
      const std::vector<std::string> subjects,
      ReadLabels(reader, kSubjectId, subjects_, kSubjects, frames, begin, count, path_));
  ORPOSE_ASSIGN_OR_RETURN(
      const std::vector<std::string> actions,
      ReadLabels(reader, kActionId, actions_, kActions, frames, begin, count, path_));
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<int64_t> frame_in_sequence,
                          reader.Rows<int64_t>(kFrameInSequence, H5T_INTEGER, H5T_NATIVE_INT64,
                                               {frames}, 0, begin, count));
  for (int64_t f = 0; f < count; ++f) {
    p.frame_info.push_back({sequences[f], subjects[f], actions[f], frame_in_sequence[f]});
  }
  return p;
}

absl::StatusOr<Predictions> ReadPredictionsFile(const std::string& path) {
  ORPOSE_ASSIGN_OR_RETURN(std::unique_ptr<PredictionsReader> reader,
                          PredictionsReader::Open(path));
  return reader->Read(0, reader->num_frames());
}

}  // namespace orpose
