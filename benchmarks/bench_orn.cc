// ORN heatmap fusion (fusion/fusion.h), one frame, single thread: 4 views (ring
// rig, 1920×1080), the totalcapture16 skeleton with its 8 IMU limbs (16 terms),
// 64×64 heatmaps, K = 200 depths over [100, 10000] mm. The heatmaps are
// Gaussian blobs at the projected joints (σ = 2 px, cut at 5σ) on a uniform
// noise floor in [0, 0.02] (dense: no sample is exactly zero, the worst case,
// like a network's raw output), or without it (*Sparse: the exactly-zero
// background that the simulator's heatmaps have, about 90% of the pixels, which
// the fusion skips exactly). Each iteration fuses a fresh copy of the frame;
// the crop is the same in every iteration, so the per-view geometry
// (undistortion of the pixel rays) is cached: BM_OrnFusionNewCrop measures the
// cost when every frame has a new crop, as in a real sequence. Without a suffix
// the vector kernels run on the widest Highway target the CPU has (AVX3, i.e.
// AVX-512, here); *Avx2 disables the AVX3 targets, so that Highway dispatches
// to AVX2; *Scalar runs the scalar reference loops.
//
//   build/bin/bench_orn
#include <random>

#include "benchmark/benchmark.h"
#include "fusion/fusion.h"
#include "hwy/targets.h"
#include "io/skeleton_io.h"
#include "tests/testing/scene.h"

namespace orpose {
namespace {

struct BenchScene {
  Skeleton skeleton;
  std::vector<Camera> cameras;
  Frame frame;
  std::vector<double> bone_lengths;
};

const BenchScene& Scene(bool distorted, bool sparse) {
  static BenchScene* scenes[4] = {nullptr, nullptr, nullptr, nullptr};
  BenchScene*& scene = scenes[(distorted ? 1 : 0) + (sparse ? 2 : 0)];
  if (scene != nullptr) return *scene;
  scene = new BenchScene;
  scene->skeleton = *LoadSkeletonPreset("totalcapture16");
  scene->cameras = testing::RingCameras(4);
  if (distorted) {
    for (Camera& camera : scene->cameras) {
      camera.distortion = Distortion::kOpenCv;
      camera.k1 = -0.2;
      camera.k2 = 0.05;
      camera.p1 = 0.001;
      camera.p2 = -0.0005;
    }
  }
  const Eigen::Matrix3Xd pose = testing::StandingPose(
      scene->skeleton, Eigen::Vector3d(0.0, 0.0, 950.0), 0.7);
  scene->frame =
      testing::RenderFrame(scene->skeleton, scene->cameras, pose, 64, 2.0);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> noise(0.0f, 0.02f);
  if (!sparse) {
    for (float& value : scene->frame.heatmaps.values()) value += noise(rng);
  }
  scene->bone_lengths = BoneLengths(scene->skeleton, pose);
  return *scene;
}

// Which kernels run: Highway's choice, Highway's choice without the AVX-512
// targets, or the scalar reference.
enum class Kernels { kBest, kAvx2, kScalar };

FusionOptions Options(FusionOptions::Type type, int stride,
                      Kernels kernels = Kernels::kBest) {
  FusionOptions options;
  options.type = type;
  options.stride = stride;
  options.scalar_reference = kernels == Kernels::kScalar;
  return options;
}

void RunFusion(benchmark::State& state, FusionOptions::Type type,
               bool distorted, int stride, bool new_crop, bool sparse = false,
               Kernels kernels = Kernels::kBest) {
  const BenchScene& scene = Scene(distorted, sparse);
  HeatmapFuser fuser(Options(type, stride, kernels));
  hwy::DisableTargets(kernels == Kernels::kAvx2 ? HWY_AVX3 | HWY_AVX3_DL : 0);
  HeatmapStack heatmaps = scene.frame.heatmaps;
  long frame = 0;
  for (auto _ : state) {
    state.PauseTiming();
    heatmaps = scene.frame.heatmaps;
    if (new_crop) {
      // Shift every crop by a fraction of a pixel: the cached geometry is
      // recomputed.
      for (int v = 0; v < heatmaps.views(); ++v) {
        Affine2d affine = heatmaps.heatmap_from_image(v);
        affine(0, 2) += 1e-3 * (++frame % 100);
        heatmaps.set_heatmap_from_image(v, affine);
      }
    }
    state.ResumeTiming();
    const absl::Status status =
        fuser.Fuse(scene.skeleton, scene.cameras, scene.bone_lengths,
                   scene.frame.imu_directions, &heatmaps);
    if (!status.ok()) {
      state.SkipWithError(std::string(status.message()).c_str());
      break;
    }
    benchmark::DoNotOptimize(heatmaps.values().data());
  }
  hwy::DisableTargets(0);
  state.counters["views"] = heatmaps.views();
  state.counters["terms"] = 2 * scene.skeleton.num_imu_limbs();
}

void BM_OrnCrossView(benchmark::State& state) {
  RunFusion(state, FusionOptions::Type::kOrnCrossView, false, 1, false);
}
void BM_OrnCrossViewNewCrop(benchmark::State& state) {
  RunFusion(state, FusionOptions::Type::kOrnCrossView, false, 1, true);
}
void BM_OrnCrossViewDistorted(benchmark::State& state) {
  RunFusion(state, FusionOptions::Type::kOrnCrossView, true, 1, false);
}
void BM_OrnCrossViewDistortedNewCrop(benchmark::State& state) {
  RunFusion(state, FusionOptions::Type::kOrnCrossView, true, 1, true);
}
void BM_OrnSameView(benchmark::State& state) {
  RunFusion(state, FusionOptions::Type::kOrnSameView, false, 1, false);
}
void BM_OrnCrossViewStride2(benchmark::State& state) {
  RunFusion(state, FusionOptions::Type::kOrnCrossView, false, 2, false);
}
void BM_OrnCrossViewSparse(benchmark::State& state) {
  RunFusion(state, FusionOptions::Type::kOrnCrossView, false, 1, false, true);
}
void BM_OrnCrossViewDistortedNewCropSparse(benchmark::State& state) {
  RunFusion(state, FusionOptions::Type::kOrnCrossView, true, 1, true, true);
}
void BM_OrnCrossViewSparseAvx2(benchmark::State& state) {
  RunFusion(state, FusionOptions::Type::kOrnCrossView, false, 1, false, true,
            Kernels::kAvx2);
}
void BM_OrnCrossViewSparseScalar(benchmark::State& state) {
  RunFusion(state, FusionOptions::Type::kOrnCrossView, false, 1, false, true,
            Kernels::kScalar);
}
void BM_OrnSameViewSparse(benchmark::State& state) {
  RunFusion(state, FusionOptions::Type::kOrnSameView, false, 1, false, true);
}
void BM_OrnCrossViewDirect(benchmark::State& state) {
  const BenchScene& scene = Scene(false, false);
  for (auto _ : state) {
    HeatmapStack heatmaps = scene.frame.heatmaps;
    const absl::Status status =
        FuseHeatmapsDirect(Options(FusionOptions::Type::kOrnCrossView, 1),
                           scene.skeleton, scene.cameras, scene.bone_lengths,
                           scene.frame.imu_directions, &heatmaps);
    if (!status.ok())
      state.SkipWithError(std::string(status.message()).c_str());
    benchmark::DoNotOptimize(heatmaps.values().data());
  }
}

BENCHMARK(BM_OrnCrossView)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrnCrossViewNewCrop)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrnCrossViewDistorted)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrnCrossViewDistortedNewCrop)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrnSameView)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrnCrossViewStride2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrnCrossViewSparse)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrnCrossViewDistortedNewCropSparse)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrnCrossViewSparseAvx2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrnCrossViewSparseScalar)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrnSameViewSparse)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OrnCrossViewDirect)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
}  // namespace orpose

BENCHMARK_MAIN();
