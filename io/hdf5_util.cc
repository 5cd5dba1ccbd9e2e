#include "io/hdf5_util.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/status_macros.h"

namespace orpose {
namespace hdf5 {
namespace {

herr_t CollectInnermostError(unsigned, const H5E_error2_t* error, void* data) {
  auto* message = static_cast<std::string*>(data);
  if (message->empty() && error->desc != nullptr) *message = error->desc;
  return 0;
}

absl::StatusOr<Handle> VariableStringType() {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  if (!type.valid() || H5Tset_size(type.get(), H5T_VARIABLE) < 0 ||
      H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0) {
    return absl::InternalError(absl::StrCat("HDF5 string type: ", TakeHdf5Error()));
  }
  return type;
}

}  // namespace

bool AbandonFile(hid_t file) {
  if (file < 0) return false;
  void* handle = nullptr;
  if (H5Fget_vfd_handle(file, H5P_DEFAULT, &handle) < 0 || handle == nullptr) {
    H5Eclear2(H5E_DEFAULT);
    return false;
  }
  const int descriptor = *static_cast<int*>(handle);
  // An anonymous in-memory file, not /dev/null: the driver truncates the file when it closes.
  const int scratch = ::memfd_create("orpose-abandoned-hdf5", MFD_CLOEXEC);
  if (scratch < 0) return false;
  const bool redirected = ::dup2(scratch, descriptor) >= 0;
  ::close(scratch);
  return redirected;
}

absl::Status ReserveFileSpace(hid_t file, uint64_t bytes, const std::string& path) {
  void* handle = nullptr;
  if (H5Fget_vfd_handle(file, H5P_DEFAULT, &handle) < 0 || handle == nullptr) {
    return Hdf5Failure(path, "/", "getting the file descriptor");
  }
  const int error = ::posix_fallocate(*static_cast<int*>(handle), 0, static_cast<off_t>(bytes));
  if (error != 0) {
    return absl::InvalidArgumentError(absl::StrCat(path, ": cannot reserve ", bytes,
                                                     " bytes on disk: ", std::strerror(error)));
  }
  return absl::OkStatus();
}

std::string TakeHdf5Error() {
  std::string message;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, CollectInnermostError, &message);
  H5Eclear2(H5E_DEFAULT);
  return message.empty() ? std::string("HDF5 error") : message;
}

absl::Status FieldError(absl::StatusCode code, const std::string& file, absl::string_view field,
                        absl::string_view message) {
  return absl::Status(code, absl::StrCat(file, ": ", field, ": ", message));
}

absl::Status Invalid(const std::string& file, absl::string_view field, absl::string_view message) {
  return FieldError(absl::StatusCode::kInvalidArgument, file, field, message);
}

absl::Status Hdf5Failure(const std::string& file, absl::string_view field, absl::string_view what) {
  return FieldError(absl::StatusCode::kDataLoss, file, field,
                    absl::StrCat(what, " failed (", TakeHdf5Error(), ")"));
}

std::string ClassName(H5T_class_t type_class) {
  switch (type_class) {
    case H5T_INTEGER:
      return "integer";
    case H5T_FLOAT:
      return "floating-point";
    case H5T_STRING:
      return "string";
    case H5T_COMPOUND:
      return "compound";
    case H5T_ENUM:
      return "enum";
    case H5T_ARRAY:
      return "array";
    case H5T_VLEN:
      return "variable-length sequence";
    default:
      return "other";
  }
}

bool LinkExists(hid_t file, const std::string& path) {
  size_t slash = 0;
  while (true) {
    slash = path.find('/', slash + 1);
    const std::string prefix = path.substr(0, slash);
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      return false;
    }
    if (slash == std::string::npos) return true;
  }
}

std::vector<hsize_t> SpaceDims(hid_t space) {
  const int rank = H5Sget_simple_extent_ndims(space);
  std::vector<hsize_t> dims(rank > 0 ? rank : 0);
  if (rank > 0) H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  return dims;
}

hsize_t Product(const std::vector<hsize_t>& dims, size_t first) {
  hsize_t product = 1;
  for (size_t i = first; i < dims.size(); ++i) product *= dims[i];
  return product;
}

absl::Status WriteStringAttribute(hid_t object, const char* name, const std::string& value,
                                  const std::string& path, absl::string_view where) {
  ORPOSE_ASSIGN_OR_RETURN(Handle type, VariableStringType());
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(H5Acreate2(object, name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                   H5Aclose);
  const char* data = value.c_str();
  if (!attribute.valid() || H5Awrite(attribute.get(), type.get(), &data) < 0) {
    return Hdf5Failure(path, where, "writing");
  }
  return absl::OkStatus();
}

absl::Status WriteIntAttribute(hid_t object, const char* name, int value, const std::string& path,
                               absl::string_view where) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attribute(H5Acreate2(object, name, H5T_STD_I32LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                   H5Aclose);
  if (!attribute.valid() || H5Awrite(attribute.get(), H5T_NATIVE_INT, &value) < 0) {
    return Hdf5Failure(path, where, "writing");
  }
  return absl::OkStatus();
}

absl::Status WriteStringDataset(hid_t file, const std::string& field,
                                const std::vector<std::string>& values, const std::string& path) {
  ORPOSE_ASSIGN_OR_RETURN(Handle type, VariableStringType());
  const hsize_t count = values.size();
  Handle space(H5Screate_simple(1, &count, nullptr), H5Sclose);
  Handle dataset(H5Dcreate2(file, field.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT,
                            H5P_DEFAULT),
                 H5Dclose);
  if (!dataset.valid()) return Hdf5Failure(path, field, "creating");
  if (count == 0) return absl::OkStatus();
  std::vector<const char*> pointers;
  for (const std::string& value : values) pointers.push_back(value.c_str());
  if (H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, pointers.data()) < 0) {
    return Hdf5Failure(path, field, "writing");
  }
  return absl::OkStatus();
}

absl::Status WriteArray(hid_t file, const std::string& field, hid_t file_type, hid_t mem_type,
                        const std::vector<hsize_t>& dims, const void* data,
                        const std::string& path) {
  Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose);
  Handle dataset(H5Dcreate2(file, field.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                            H5P_DEFAULT),
                 H5Dclose);
  if (!dataset.valid()) return Hdf5Failure(path, field, "creating");
  if (Product(dims) > 0 &&
      H5Dwrite(dataset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) {
    return Hdf5Failure(path, field, "writing");
  }
  return absl::OkStatus();
}

absl::Status CreateGroup(hid_t file, const char* name, const std::string& path) {
  Handle group(H5Gcreate2(file, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!group.valid()) return Hdf5Failure(path, name, "creating the group");
  return absl::OkStatus();
}

}  // namespace hdf5
}  // namespace orpose
