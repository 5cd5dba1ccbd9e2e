// `orpose plot`: PNG figures of a run (scripts/plot_run.py, run with Debian's /usr/bin/python3
// and matplotlib): per-joint errors per stage, the error over time, a 3D skeleton of a frame and
// each view's crop with the frame's joints (through the orpose module next to this binary:
// build/bin/orpose → build/python).

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "absl/strings/str_cat.h"
#include "examples/commands.h"
#include "gflags/gflags.h"

DEFINE_string(plot_run, "", "plot: a run's output folder (holding predictions.h5)");
DEFINE_int32(plot_frame, 0, "plot: the row of the run whose 3D skeleton and crops to draw");

namespace orpose {

int RunPlotCommand(const CommandContext& context) {
  (void)context;
  if (FLAGS_plot_run.empty() || FLAGS_out.empty()) {
    return ReportError("plot", absl::InvalidArgumentError("--plot_run and --out are required"));
  }
  const std::string predictions = FLAGS_plot_run + "/predictions.h5";
  if (!std::filesystem::exists(predictions)) {
    return ReportError("plot", absl::NotFoundError(absl::StrCat(predictions, ": no such file")));
  }
  const std::string script = std::string(ORPOSE_CONFIG_DIR) + "/../scripts/plot_run.py";
  auto quote = [](const std::string& text) { return "'" + text + "'"; };
  std::error_code error;
  const std::filesystem::path binary = std::filesystem::read_symlink("/proc/self/exe", error);
  std::string python_path = (binary.parent_path().parent_path() / "python").string();
  if (const char* inherited = std::getenv("PYTHONPATH"); inherited && *inherited) {
    python_path = absl::StrCat(python_path, ":", inherited);
  }
  const std::string command =
      absl::StrCat("PYTHONPATH=", quote(python_path), " /usr/bin/python3 ", quote(script), " ",
                   quote(FLAGS_plot_run), " ", quote(FLAGS_out), " ", FLAGS_plot_frame, " ",
                   quote(ORPOSE_CONFIG_DIR));
  const int status = std::system(command.c_str());
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return ReportError("plot", absl::InvalidArgumentError(absl::StrCat(
                                   "the plotting script failed (needs /usr/bin/python3 with h5py, "
                                   "matplotlib and yaml): ", command)));
  }
  return kExitOk;
}

}  // namespace orpose
