#include "tests/testing/cli.h"

#include <sys/wait.h>

#include <cstdio>
#include <memory>
#include <vector>

#include "core/skeleton.h"
#include "core/status_macros.h"
#include "io/dataset.h"
#include "io/skeleton_io.h"
#include "tests/testing/scene.h"

namespace orpose::testing {

CommandResult RunCli(const std::string& arguments) {
  const std::string command = std::string(ORPOSE_CLI_PATH) + " " + arguments + " 2>&1";
  CommandResult result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  while (fgets(buffer, sizeof(buffer), pipe) != nullptr) result.output += buffer;
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

absl::Status WriteSceneDataset(const std::string& path, int frames) {
  ORPOSE_ASSIGN_OR_RETURN(const Skeleton skeleton, LoadSkeletonPreset("totalcapture16"));
  DatasetHeader header = SceneHeader(skeleton, SingleRig(RingCameras(4)));
  std::vector<Eigen::Matrix3Xd> poses;
  for (int f = 0; f < frames; ++f) {
    poses.push_back(StandingPose(skeleton, Eigen::Vector3d(100.0 * f, 0, 950), 0.3 * f));
  }
  ORPOSE_ASSIGN_OR_RETURN(header.bone_length_template_mm, MeanBoneLengths(skeleton, poses));
  ORPOSE_ASSIGN_OR_RETURN(std::unique_ptr<DatasetWriter> writer,
                          DatasetWriter::Create(path, header));
  for (int f = 0; f < frames; ++f) {
    Frame frame = RenderFrame(skeleton, header.rigs[0].cameras, poses[f]);
    frame.index = f;
    frame.info.sequence = "scene";
    frame.info.subject = "s1";
    frame.info.action = "stand";
    frame.info.frame_in_sequence = f;
    frame.info.frame_rate_hz = 30.0;
    ORPOSE_RETURN_IF_ERROR(writer->Append(frame));
  }
  return writer->Close();
}

}  // namespace orpose::testing
