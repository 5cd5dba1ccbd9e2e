#include "experiments/run_output_check.h"

#include <filesystem>

#include "absl/strings/str_cat.h"

namespace orpose {

absl::Status CheckCompleteRunOutput(const std::string& dir) {
  std::error_code error;
  if (!std::filesystem::is_directory(dir, error)) {
    return absl::NotFoundError(absl::StrCat(dir, ": no such output directory"));
  }
  for (const char* file : kRunOutputFiles) {
    if (!std::filesystem::is_regular_file(std::filesystem::path(dir) / file, error)) {
      return absl::FailedPreconditionError(
          absl::StrCat(dir, ": not a complete run output (", file, " is missing)"));
    }
  }
  return absl::OkStatus();
}

}  // namespace orpose
