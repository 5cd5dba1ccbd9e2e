#include "experiments/run_output_check.h"

#include <filesystem>
#include <fstream>
#include <sstream>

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

absl::StatusOr<std::string> ReadTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat(path, ": cannot open"));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

absl::StatusOr<nlohmann::ordered_json> ReadJsonFile(const std::string& path) {
  absl::StatusOr<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  try {
    return nlohmann::ordered_json::parse(*text);
  } catch (const nlohmann::ordered_json::exception& e) {
    return absl::DataLossError(absl::StrCat(path, ": invalid JSON: ", e.what()));
  }
}

}  // namespace orpose
