#include "experiments/experiment.h"

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "core/skeleton.h"
#include "core/status_macros.h"
#include "fusion/fusion.h"
#include "io/config.h"
#include "io/dataset.h"
#include "io/predictions.h"
#include "io/skeleton_io.h"
#include "solvers/registry.h"

namespace orpose {
namespace {

using Clock = std::chrono::steady_clock;

double MillisecondsSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The experiment config, read strictly.
struct ExperimentConfig {
  std::string dataset_path;
  int64_t frame_start = 0;
  int64_t frame_count = -1;  // -1: to the end
  int64_t frame_step = 1;
  std::string bone_lengths = "dataset";  // "dataset" or a bone-lengths YAML file
  FusionOptions fusion;
  std::vector<SolverStage> stages;
  std::string output_dir;
};

absl::StatusOr<ExperimentConfig> ReadExperimentConfig(const ConfigNode& root,
                                                      const ExperimentRequest& request) {
  ExperimentConfig config;
  if (request.dataset_path.empty()) {
    ORPOSE_RETURN_IF_ERROR(root.GetRequired("dataset", &config.dataset_path));
  } else {
    ORPOSE_RETURN_IF_ERROR(root.Get("dataset", &config.dataset_path));
    config.dataset_path = request.dataset_path;
  }
  if (root.Has("frames")) {
    ORPOSE_ASSIGN_OR_RETURN(const ConfigNode frames, root.Child("frames"));
    int start = 0, count = -1, step = 1;
    ORPOSE_RETURN_IF_ERROR(frames.GetInRange("start", 0, 1 << 30, &start));
    ORPOSE_RETURN_IF_ERROR(frames.GetInRange("count", -1, 1 << 30, &count));
    ORPOSE_RETURN_IF_ERROR(frames.GetInRange("step", 1, 1 << 30, &step));
    ORPOSE_RETURN_IF_ERROR(frames.CheckNoUnknownKeys());
    config.frame_start = start;
    config.frame_count = count;
    config.frame_step = step;
  }
  ORPOSE_RETURN_IF_ERROR(root.Get("bone_lengths", &config.bone_lengths));
  if (root.Has("fusion")) {
    ORPOSE_ASSIGN_OR_RETURN(const ConfigNode fusion, root.Child("fusion"));
    ORPOSE_ASSIGN_OR_RETURN(config.fusion, FusionOptions::FromConfig(fusion));
  }
  ORPOSE_ASSIGN_OR_RETURN(const std::vector<ConfigNode> pipeline, root.ChildList("pipeline"));
  if (pipeline.empty()) return root.Error("pipeline", "expected at least one solver stage");
  bool seen_sequence_stage = false;
  for (const ConfigNode& stage_config : pipeline) {
    ORPOSE_ASSIGN_OR_RETURN(SolverStage stage, CreateSolverStage(stage_config));
    if (stage.frame_solver != nullptr && seen_sequence_stage) {
      return stage_config.Error(
          "type", absl::StrCat("the frame solver '", stage.type,
                               "' follows a sequence solver; sequence stages must come last"));
    }
    seen_sequence_stage = seen_sequence_stage || stage.sequence_solver != nullptr;
    config.stages.push_back(std::move(stage));
  }
  if (!request.output_dir.empty()) {
    config.output_dir = request.output_dir;
  } else {
    config.output_dir =
        absl::StrCat("results/", std::filesystem::path(request.config_path).stem().string());
  }
  if (root.Has("outputs")) {
    ORPOSE_ASSIGN_OR_RETURN(const ConfigNode outputs, root.Child("outputs"));
    std::string dir;
    ORPOSE_RETURN_IF_ERROR(outputs.Get("dir", &dir));
    if (!dir.empty() && request.output_dir.empty()) config.output_dir = dir;
    ORPOSE_RETURN_IF_ERROR(outputs.CheckNoUnknownKeys());
  }
  ORPOSE_RETURN_IF_ERROR(root.CheckNoUnknownKeys());
  return config;
}

// ---- JSON and Markdown output ----

std::string JsonNumber(double value) {
  if (!std::isfinite(value)) return "null";
  return absl::StrFormat("%.6g", value);
}

std::string JsonString(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += absl::StrFormat("\\u%04x", static_cast<int>(c));
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string JsonGroupTable(const GroupTable& table) {
  std::vector<std::string> fields;
  for (std::size_t i = 0; i < kGroupColumns.size(); ++i) {
    fields.push_back(absl::StrCat(JsonString(std::string(kGroupColumns[i])), ": ",
                                  JsonNumber(table[i])));
  }
  return absl::StrCat("{", absl::StrJoin(fields, ", "), "}");
}

std::string MarkdownRow(const std::string& label, const GroupTable& table) {
  std::string row = absl::StrCat("| ", label, " |");
  for (double value : table) {
    absl::StrAppend(&row, " ", std::isfinite(value) ? absl::StrFormat("%.1f", value) : "–", " |");
  }
  return row + "\n";
}

std::string MarkdownHeader(const std::string& first_column) {
  std::string header = absl::StrCat("| ", first_column, " |");
  std::string rule = "|---|";
  for (std::string_view column : kGroupColumns) {
    absl::StrAppend(&header, " ", std::string(column), " |");
    rule += "---|";
  }
  return absl::StrCat(header, "\n", rule, "\n");
}

std::string MetricsJson(const ExperimentResult& result) {
  const StageFigures& last = result.stages.back();
  std::vector<std::string> names, times, pckh;
  for (const StageFigures& stage : result.stages) names.push_back(JsonString(stage.name));
  times.push_back(absl::StrCat("\"fusion\": ", JsonNumber(result.fusion_time_ms_per_frame)));
  // A stage type may appear twice in a pipeline; its time key then gets "#2", "#3", ...
  std::map<std::string, int> seen;
  for (const StageFigures& stage : result.stages) {
    const int n = ++seen[stage.name];
    const std::string key = n == 1 ? stage.name : absl::StrCat(stage.name, "#", n);
    times.push_back(absl::StrCat(JsonString(key), ": ", JsonNumber(stage.time_ms_per_frame)));
  }
  times.push_back(absl::StrCat("\"total\": ", JsonNumber(result.total_time_ms_per_frame)));
  for (std::size_t t = 0; t < kPckhThresholdNames.size(); ++t) {
    pckh.push_back(absl::StrCat(JsonString(std::string(kPckhThresholdNames[t])), ": ",
                                JsonGroupTable(result.pckh[t])));
  }
  return absl::StrCat("{\n  \"frames\": ", result.frames, ",\n  \"pipeline\": [",
                      absl::StrJoin(names, ", "), "],\n  \"mpjpe_mm\": ",
                      JsonGroupTable(last.mpjpe_mm), ",\n  \"pa_mpjpe_mm\": ",
                      JsonGroupTable(last.pa_mpjpe_mm), ",\n  \"pckh\": {",
                      absl::StrJoin(pckh, ", "), "},\n  \"time_ms_per_frame\": {",
                      absl::StrJoin(times, ", "), "}\n}\n");
}

std::string MetricsMarkdown(const ExperimentResult& result, const std::string& config_path,
                            const std::string& dataset_path, const std::string& fusion_name) {
  std::string md = absl::StrCat("# ", config_path, "\n\nDataset `", dataset_path, "`, ",
                                result.frames, " frames, fusion `", fusion_name,
                                "`, pipeline `");
  std::vector<std::string> names;
  for (const StageFigures& stage : result.stages) names.push_back(stage.name);
  absl::StrAppend(&md, absl::StrJoin(names, " → "), "`.\n\n## MPJPE (mm)\n\n",
                  MarkdownHeader("stage"));
  for (const StageFigures& stage : result.stages) md += MarkdownRow(stage.name, stage.mpjpe_mm);
  absl::StrAppend(&md, "\n## PA-MPJPE (mm)\n\n", MarkdownHeader("stage"));
  for (const StageFigures& stage : result.stages) {
    md += MarkdownRow(stage.name, stage.pa_mpjpe_mm);
  }
  absl::StrAppend(&md, "\n## PCKh (%) of the heatmaps entering the solvers\n\n",
                  MarkdownHeader("threshold"));
  for (std::size_t t = 0; t < kPckhThresholdNames.size(); ++t) {
    md += MarkdownRow(absl::StrCat("@", std::string(kPckhThresholdNames[t])), result.pckh[t]);
  }
  absl::StrAppend(&md, "\n## Time (ms per frame)\n\n| stage | ms | failed frames |\n|---|---|---|\n",
                  absl::StrFormat("| fusion (%s) | %.2f | 0 |\n", fusion_name,
                                  result.fusion_time_ms_per_frame));
  for (const StageFigures& stage : result.stages) {
    absl::StrAppend(&md, absl::StrFormat("| %s | %.2f | %d |\n", stage.name,
                                         stage.time_ms_per_frame, stage.failed_frames));
  }
  absl::StrAppend(&md, absl::StrFormat("| total | %.2f | |\n", result.total_time_ms_per_frame));
  return md;
}

// Per stage: the Ceres-style summaries, reduced to what a researcher compares.
struct StageLog {
  long solves = 0;  // frames for a frame stage, clips for a sequence stage
  double iterations = 0.0;
  double initial_cost = 0.0, final_cost = 0.0;
  long costed = 0;
  std::map<std::string, long> terminations;
  std::vector<std::string> first_failures;  // a few messages, in frame order
};

// `dataset_identity` names the file the run read (path, size, modification time), so runs on
// different versions of a regenerated dataset can be told apart.
std::string SolverSummaryJson(const ExperimentResult& result, const std::vector<StageLog>& logs,
                              const std::string& dataset_identity) {
  std::vector<std::string> stages;
  for (std::size_t s = 0; s < result.stages.size(); ++s) {
    const StageFigures& figures = result.stages[s];
    const StageLog& log = logs[s];
    std::vector<std::string> terminations, failures;
    for (const auto& [name, count] : log.terminations) {
      terminations.push_back(absl::StrCat(JsonString(name), ": ", count));
    }
    for (const std::string& message : log.first_failures) failures.push_back(JsonString(message));
    const double solves = std::max<double>(1.0, log.solves);
    stages.push_back(absl::StrCat(
        "    {\"stage\": ", JsonString(figures.name),
        ", \"time_ms_per_frame\": ", JsonNumber(figures.time_ms_per_frame),
        ", \"failed_frames\": ", figures.failed_frames,
        ", \"solves\": ", log.solves,
        ", \"mean_iterations_per_solve\": ", JsonNumber(log.iterations / solves),
        ", \"mean_initial_cost\": ",
        JsonNumber(log.costed > 0 ? log.initial_cost / log.costed : NAN),
        ", \"mean_final_cost\": ", JsonNumber(log.costed > 0 ? log.final_cost / log.costed : NAN),
        ", \"terminations\": {", absl::StrJoin(terminations, ", "), "}",
        ", \"mpjpe_mm\": ", JsonGroupTable(figures.mpjpe_mm),
        ", \"pa_mpjpe_mm\": ", JsonGroupTable(figures.pa_mpjpe_mm),
        ", \"first_failures\": [", absl::StrJoin(failures, ", "), "]}"));
  }
  return absl::StrCat("{\n  \"dataset\": ", dataset_identity, ",\n  \"stages\": [\n",
                      absl::StrJoin(stages, ",\n"), "\n  ]\n}\n");
}

std::string DatasetIdentity(const std::string& path, int64_t frames_in_file) {
  struct stat info {};
  const bool found = ::stat(path.c_str(), &info) == 0;
  return absl::StrCat("{\"path\": ", JsonString(path), ", \"bytes\": ",
                      found ? static_cast<int64_t>(info.st_size) : 0,
                      ", \"modified_unix_s\": ", found ? static_cast<int64_t>(info.st_mtime) : 0,
                      ", \"frames_in_file\": ", frames_in_file, "}");
}

void RecordSummary(const SolveSummary& summary, StageLog* log) {
  ++log->solves;
  log->iterations += summary.iterations;
  if (std::isfinite(summary.initial_cost) && std::isfinite(summary.final_cost)) {
    log->initial_cost += summary.initial_cost;
    log->final_cost += summary.final_cost;
    ++log->costed;
  }
  if (!summary.termination.empty()) ++log->terminations[summary.termination];
}

void RecordFailure(const absl::Status& status, StageLog* log) {
  if (log->first_failures.size() < 5) log->first_failures.emplace_back(status.message());
}

}  // namespace

absl::StatusOr<ExperimentResult> RunExperiment(const ExperimentRequest& request,
                                               std::ostream& progress) {
  // The config, with the overrides applied before it is read.
  YAML::Node document;
  if (!std::filesystem::exists(request.config_path)) {
    return absl::NotFoundError(absl::StrCat(request.config_path, ": no such config file"));
  }
  try {
    document = YAML::LoadFile(request.config_path);
  } catch (const YAML::Exception& e) {
    return absl::InvalidArgumentError(absl::StrCat(request.config_path, ":", e.mark.line + 1,
                                                   ": invalid YAML: ", e.msg));
  }
  for (const std::string& assignment : request.overrides) {
    ORPOSE_RETURN_IF_ERROR(ApplyOverride(assignment, &document));
  }
  ORPOSE_ASSIGN_OR_RETURN(const ConfigNode root,
                          ConfigNode::FromYaml(document, request.config_path, ""));
  ORPOSE_ASSIGN_OR_RETURN(ExperimentConfig config, ReadExperimentConfig(root, request));

  // The dataset and what the solvers share.
  ORPOSE_ASSIGN_OR_RETURN(std::unique_ptr<DatasetReader> reader,
                          DatasetReader::Open(config.dataset_path));
  const DatasetHeader& header = reader->header();
  ORPOSE_ASSIGN_OR_RETURN(const Skeleton skeleton, LoadSkeletonPreset(header.skeleton_name));
  ORPOSE_RETURN_IF_ERROR(CheckHeaderMatchesSkeleton(header, skeleton, config.dataset_path));
  std::vector<double> bone_lengths;
  if (config.bone_lengths == "dataset") {
    if (!header.bone_length_template_mm.has_value()) {
      return root.Error("bone_lengths", absl::StrCat("the dataset ", config.dataset_path,
                                                     " has no bone-length template; give a "
                                                     "bone-lengths file"));
    }
    bone_lengths = *header.bone_length_template_mm;
  } else {
    ORPOSE_ASSIGN_OR_RETURN(bone_lengths, LoadBoneLengthsFile(skeleton, config.bone_lengths));
  }
  const int64_t available = reader->num_frames();
  if (config.frame_start >= available) {
    return absl::OutOfRangeError(absl::StrCat(request.config_path, ": frames.start: ",
                                              config.frame_start, " but the dataset ",
                                              config.dataset_path, " has ", available,
                                              " frames"));
  }
  std::vector<int64_t> rows;
  for (int64_t row = config.frame_start;
       row < available && (config.frame_count < 0 ||
                           static_cast<int64_t>(rows.size()) < config.frame_count);
       row += config.frame_step) {
    rows.push_back(row);
  }

  // Frame stages, frame by frame; the poses of every stage are kept (they are small).
  const std::size_t num_stages = config.stages.size();
  const std::size_t num_frames = rows.size();
  std::vector<std::vector<PoseEstimate>> poses(num_stages, std::vector<PoseEstimate>(num_frames));
  std::vector<std::vector<bool>> has_pose(num_stages, std::vector<bool>(num_frames, false));
  std::vector<FrameObservations> observations;
  std::vector<std::optional<Eigen::Matrix3Xd>> truths(num_frames);
  std::vector<FrameInfo> infos(num_frames);
  std::vector<double> stage_ms(num_stages, 0.0);
  std::vector<StageLog> logs(num_stages);
  std::vector<long> failures(num_stages, 0);
  double fusion_ms = 0.0;
  PckhAccumulator pckh(skeleton);
  HeatmapFuser fuser(config.fusion);  // keeps its buffers and per-view geometry across frames
  const bool has_sequence_stage = config.stages.back().sequence_solver != nullptr;
  const Clock::time_point run_start = Clock::now();
  Clock::time_point last_progress = run_start;

  for (std::size_t f = 0; f < num_frames; ++f) {
    ORPOSE_ASSIGN_OR_RETURN(Frame frame, reader->ReadFrame(rows[f]));
    const Clock::time_point fusion_start = Clock::now();
    if (config.fusion.type != FusionOptions::Type::kNone) {
      ORPOSE_RETURN_IF_ERROR(fuser.Fuse(skeleton, header.cameras, bone_lengths,
                                        frame.imu_directions, &frame.heatmaps));
    }
    fusion_ms += MillisecondsSince(fusion_start);
    if (frame.ground_truth.has_value()) pckh.Add(frame.heatmaps, header.cameras, *frame.ground_truth);
    truths[f] = frame.ground_truth;
    infos[f] = frame.info;
    if (has_sequence_stage) observations.push_back(ExtractObservations(frame));

    const PoseEstimate* previous = nullptr;
    for (std::size_t s = 0; s < num_stages && config.stages[s].frame_solver != nullptr; ++s) {
      const PoseProblem problem{skeleton, header.cameras, frame, bone_lengths, previous};
      const Clock::time_point stage_start = Clock::now();
      absl::StatusOr<SolveResult> result = config.stages[s].frame_solver->Solve(problem);
      stage_ms[s] += MillisecondsSince(stage_start);
      if (result.ok()) {
        poses[s][f] = std::move(result->pose);
        has_pose[s][f] = true;
        RecordSummary(result->summary, &logs[s]);
      } else {
        ++failures[s];
        RecordFailure(result.status(), &logs[s]);
        if (previous != nullptr) {  // keep the previous stage's pose
          poses[s][f] = *previous;
          has_pose[s][f] = true;
        }
      }
      previous = has_pose[s][f] ? &poses[s][f] : nullptr;
    }
    if (MillisecondsSince(last_progress) > 2000.0) {
      last_progress = Clock::now();
      progress << absl::StrFormat("orpose run: frame %d/%d, %.1f s\n", f + 1, num_frames,
                                  MillisecondsSince(run_start) / 1000.0);
      progress.flush();
    }
  }

  // Sequence stages: each clip (consecutive frames of one sequence) in one problem.
  for (std::size_t s = 0; s < num_stages; ++s) {
    if (config.stages[s].sequence_solver == nullptr) continue;
    if (s == 0) {
      return root.Error("pipeline", absl::StrCat("the sequence solver '", config.stages[s].type,
                                                 "' needs a frame stage before it to seed it"));
    }
    std::size_t clip_start = 0;
    while (clip_start < num_frames) {
      std::size_t clip_end = clip_start + 1;
      while (clip_end < num_frames &&
             observations[clip_end].info.sequence == observations[clip_start].info.sequence) {
        ++clip_end;
      }
      bool seeded = true;
      for (std::size_t f = clip_start; f < clip_end; ++f) seeded = seeded && has_pose[s - 1][f];
      if (!seeded) {
        failures[s] += clip_end - clip_start;
        RecordFailure(absl::FailedPreconditionError(absl::StrCat(
                          "sequence '", observations[clip_start].info.sequence,
                          "': the previous stage failed on some of its frames")),
                      &logs[s]);
      } else {
        const std::vector<FrameObservations> clip(observations.begin() + clip_start,
                                                  observations.begin() + clip_end);
        const std::vector<PoseEstimate> initial(poses[s - 1].begin() + clip_start,
                                                poses[s - 1].begin() + clip_end);
        const SequenceProblem problem{skeleton, header.cameras, bone_lengths, clip, initial};
        const Clock::time_point stage_start = Clock::now();
        absl::StatusOr<std::vector<SolveResult>> results =
            config.stages[s].sequence_solver->SolveSequence(problem);
        stage_ms[s] += MillisecondsSince(stage_start);
        if (results.ok() && results->size() == clip.size()) {
          for (std::size_t f = clip_start; f < clip_end; ++f) {
            poses[s][f] = std::move((*results)[f - clip_start].pose);
            has_pose[s][f] = true;
          }
          if (!results->empty()) RecordSummary(results->front().summary, &logs[s]);
        } else {
          failures[s] += clip_end - clip_start;
          RecordFailure(results.ok() ? absl::InternalError("wrong number of poses returned")
                                     : results.status(),
                        &logs[s]);
        }
      }
      if (!has_pose[s][clip_start]) {
        for (std::size_t f = clip_start; f < clip_end; ++f) {
          poses[s][f] = poses[s - 1][f];
          has_pose[s][f] = has_pose[s - 1][f];
        }
      }
      clip_start = clip_end;
    }
  }

  // Metrics: every stage over the frames its last stage answered (the same set for all).
  ExperimentResult result;
  result.output_dir = config.output_dir;
  result.frames = static_cast<long>(num_frames);
  const double frames = std::max<double>(1.0, num_frames);
  result.fusion_time_ms_per_frame = fusion_ms / frames;
  result.total_time_ms_per_frame = result.fusion_time_ms_per_frame;
  for (std::size_t s = 0; s < num_stages; ++s) {
    PoseErrorAccumulator errors(skeleton);
    for (std::size_t f = 0; f < num_frames; ++f) {
      if (has_pose[num_stages - 1][f] && has_pose[s][f] && truths[f].has_value()) {
        errors.Add(poses[s][f].joints, *truths[f]);
      }
    }
    StageFigures figures;
    figures.name = config.stages[s].type;
    figures.mpjpe_mm = errors.Mpjpe();
    figures.pa_mpjpe_mm = errors.PaMpjpe();
    figures.time_ms_per_frame = stage_ms[s] / frames;
    figures.failed_frames = failures[s];
    result.total_time_ms_per_frame += figures.time_ms_per_frame;
    result.stages.push_back(figures);
  }
  for (std::size_t t = 0; t < kPckhThresholds.size(); ++t) result.pckh[t] = pckh.Table(t);
  result.metrics_markdown = MetricsMarkdown(result, request.config_path, config.dataset_path,
                                            config.fusion.TypeName());

  // Outputs, each complete or absent.
  std::error_code error;
  std::filesystem::create_directories(config.output_dir, error);
  if (error) {
    return absl::PermissionDeniedError(
        absl::StrCat(config.output_dir, ": cannot create the output directory: ", error.message()));
  }
  const std::filesystem::path dir(config.output_dir);
  std::vector<std::string> stage_names;
  for (const StageFigures& stage : result.stages) stage_names.push_back(stage.name);
  ORPOSE_ASSIGN_OR_RETURN(
      std::unique_ptr<PredictionsWriter> predictions,
      PredictionsWriter::Create((dir / "predictions.h5").string(), skeleton.joint_names,
                                stage_names, static_cast<int64_t>(num_frames)));
  predictions->set_dataset_path(config.dataset_path);
  for (std::size_t f = 0; f < num_frames; ++f) {
    const int64_t row = static_cast<int64_t>(f);
    ORPOSE_RETURN_IF_ERROR(predictions->SetFrame(row, rows[f], infos[f]));
    if (truths[f].has_value()) ORPOSE_RETURN_IF_ERROR(predictions->SetGroundTruth(row, *truths[f]));
    for (std::size_t s = 0; s < num_stages; ++s) {
      if (has_pose[s][f]) {
        ORPOSE_RETURN_IF_ERROR(predictions->Set(row, static_cast<int>(s), poses[s][f].joints,
                                                poses[s][f].confidence));
      }  // else: left NaN, a frame the stage could not answer
    }
  }
  ORPOSE_RETURN_IF_ERROR(predictions->Close());
  ORPOSE_RETURN_IF_ERROR(
      WriteTextFileAtomically((dir / "metrics.json").string(), MetricsJson(result)));
  ORPOSE_RETURN_IF_ERROR(
      WriteTextFileAtomically((dir / "metrics.md").string(), result.metrics_markdown));
  ORPOSE_RETURN_IF_ERROR(WriteTextFileAtomically((dir / "solver_summary.json").string(),
                                                 SolverSummaryJson(result, logs, DatasetIdentity(config.dataset_path, available))));
  YAML::Node resolved = YAML::Clone(document);
  resolved["dataset"] = config.dataset_path;
  YAML::Emitter emitter;
  emitter << resolved;
  ORPOSE_RETURN_IF_ERROR(WriteTextFileAtomically(
      (dir / "config.resolved.yaml").string(),
      absl::StrCat("# ", request.config_path,
                   request.overrides.empty()
                       ? std::string()
                       : absl::StrCat(" with --set ", absl::StrJoin(request.overrides, " --set ")),
                   "\n", emitter.c_str(), "\n")));
  return result;
}

}  // namespace orpose
