#include "fusion/fusion.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#include "Eigen/Geometry"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/status_macros.h"
#include "fusion/fusion_kernels.h"

namespace orpose {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// One fusion term: the heatmap of `target_joint` (J1) is enhanced by that of
// `source_joint` (J2) displaced by `offset_mm` = Q − P (±o·l).
struct FusionTerm {
  int target_joint = -1;
  int source_joint = -1;
  Eigen::Vector3d offset_mm = Eigen::Vector3d::Zero();
};

absl::Status ValidateInputs(const FusionOptions& options,
                            const Skeleton& skeleton,
                            const std::vector<Camera>& cameras,
                            const std::vector<double>& bone_lengths_mm,
                            const ImuDirections& imu_directions,
                            const HeatmapStack* heatmaps) {
  ORPOSE_RETURN_IF_ERROR(options.Validate());
  if (heatmaps == nullptr)
    return absl::InvalidArgumentError("fusion: no heatmaps given");
  if (options.type == FusionOptions::Type::kNone) return absl::OkStatus();
  if (heatmaps->empty())
    return absl::InvalidArgumentError("fusion: the heatmap stack is empty");
  if (heatmaps->views() != static_cast<int>(cameras.size())) {
    return absl::InvalidArgumentError(
        absl::StrFormat("fusion: %d heatmap views but %d cameras",
                        heatmaps->views(), cameras.size()));
  }
  if (heatmaps->joints() != skeleton.num_joints()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "fusion: heatmaps have %d joints but skeleton '%s' has %d",
        heatmaps->joints(), skeleton.name, skeleton.num_joints()));
  }
  if (static_cast<int>(bone_lengths_mm.size()) != skeleton.num_bones()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "fusion: %d bone lengths given but skeleton '%s' has %d bones",
        bone_lengths_mm.size(), skeleton.name, skeleton.num_bones()));
  }
  if (imu_directions.cols() != skeleton.num_imu_limbs()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "fusion: %d IMU directions given but skeleton '%s' has %d IMU limbs",
        imu_directions.cols(), skeleton.name, skeleton.num_imu_limbs()));
  }
  if (static_cast<int>(skeleton.imu_limb_bones.size()) !=
      skeleton.num_imu_limbs()) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "fusion: skeleton '%s' has %d IMU limbs but %d IMU limb bones",
        skeleton.name, skeleton.num_imu_limbs(),
        skeleton.imu_limb_bones.size()));
  }
  for (int b = 0; b < skeleton.num_imu_limbs(); ++b) {
    const int bone = skeleton.imu_limb_bones[b];
    if (bone < 0 || bone >= skeleton.num_bones()) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "fusion: skeleton '%s': IMU limb %d refers to bone %d", skeleton.name,
          b, bone));
    }
    const double length = bone_lengths_mm[bone];
    if (!std::isfinite(length) || length < 0.0) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "fusion: bone length of IMU limb %d (%s-%s) must be finite and >= 0, "
          "found %g",
          b, skeleton.joint_names[skeleton.imu_limbs[b].parent],
          skeleton.joint_names[skeleton.imu_limbs[b].child], length));
    }
  }
  for (size_t v = 0; v < cameras.size(); ++v) {
    ORPOSE_RETURN_IF_ERROR(cameras[v].Validate());
    const Eigen::Matrix2d linear =
        heatmaps->heatmap_from_image(v).leftCols<2>();
    if (!heatmaps->heatmap_from_image(v).allFinite() ||
        !(std::abs(linear.determinant()) > 1e-12)) {
      return absl::InvalidArgumentError(
          absl::StrFormat("fusion: view %d: the crop affine heatmap_from_image "
                          "is singular or not finite",
                          v));
    }
  }
  return absl::OkStatus();
}

// The terms of every IMU limb with a reading, in limb order, and per joint the
// number of terms that enhance it.
std::vector<FusionTerm> MakeTerms(const Skeleton& skeleton,
                                  const std::vector<double>& bone_lengths_mm,
                                  const ImuDirections& imu_directions,
                                  std::vector<int>* terms_per_joint) {
  std::vector<FusionTerm> terms;
  terms_per_joint->assign(skeleton.num_joints(), 0);
  for (int b = 0; b < skeleton.num_imu_limbs(); ++b) {
    const Eigen::Vector3d direction = imu_directions.col(b);
    if (IsMissing(direction) || !direction.allFinite()) continue;
    const Bone& limb = skeleton.imu_limbs[b];
    const Eigen::Vector3d limb_vector =
        direction.normalized() * bone_lengths_mm[skeleton.imu_limb_bones[b]];
    // The child from the parent: Q = P − o·l is where the parent is when the
    // child is at P.
    terms.push_back({limb.child, limb.parent, -limb_vector});
    terms.push_back({limb.parent, limb.child, limb_vector});
    ++(*terms_per_joint)[limb.child];
    ++(*terms_per_joint)[limb.parent];
  }
  return terms;
}

// The value of the pixel nearest to an image point (rounded half to even in
// heatmap coordinates); 0 outside the map.
double SampleNearest(const HeatmapStack& heatmaps, int view, int joint,
                     const Eigen::Vector2d& pixel_in_image) {
  const Eigen::Vector2d p = heatmaps.ImageToHeatmap(view, pixel_in_image);
  const double x = std::nearbyint(p.x()), y = std::nearbyint(p.y());
  if (!(x >= 0 && y >= 0 && x < heatmaps.width() && y < heatmaps.height())) {
    return 0.0;
  }
  return heatmaps.map(view, joint)[static_cast<int>(y) * heatmaps.width() +
                                   static_cast<int>(x)];
}

std::vector<double> LogUniformDepths(const FusionOptions& options) {
  std::vector<double> depths(options.depth_samples);
  const double log_ratio =
      std::log(options.depth_max_mm / options.depth_min_mm);
  for (int k = 0; k < options.depth_samples; ++k) {
    depths[k] = options.depth_min_mm *
                std::exp(log_ratio * k / (options.depth_samples - 1));
  }
  return depths;
}

// λ H1 + (1 − λ) T̄ for every joint with at least one term; `term_sum` holds Σ
// over terms of T at every pixel, [V][J][H·W].
void Blend(const FusionOptions& options,
           const std::vector<int>& terms_per_joint,
           const std::vector<float>& term_sum, HeatmapStack* heatmaps) {
  const size_t pixels =
      static_cast<size_t>(heatmaps->height()) * heatmaps->width();
  const float lambda = static_cast<float>(options.lambda);
  for (int v = 0; v < heatmaps->views(); ++v) {
    for (int j = 0; j < heatmaps->joints(); ++j) {
      if (terms_per_joint[j] == 0) continue;
      const float scale = (1.0f - lambda) / terms_per_joint[j];
      float* map = heatmaps->map(v, j);
      const float* sum =
          term_sum.data() +
          (static_cast<size_t>(v) * heatmaps->joints() + j) * pixels;
      for (size_t p = 0; p < pixels; ++p)
        map[p] = lambda * map[p] + scale * sum[p];
    }
  }
}

// log2 to within kApproxLog2Error: exponent + ((q0 m + q1) m − q2) for x =
// 2^exponent · m, m in [1, 2) (no division).
inline float ApproxLog2(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  const int exponent = static_cast<int>((bits >> 23) & 0xff) - 127;
  bits = (bits & 0x007fffffu) | 0x3f800000u;
  float mantissa;
  std::memcpy(&mantissa, &bits, sizeof(mantissa));
  return static_cast<float>(exponent) +
         ((fusion_internal::kLog2Quadratic[0] * mantissa +
           fusion_internal::kLog2Quadratic[1]) *
              mantissa -
          fusion_internal::kLog2Quadratic[2]);
}

// The evaluation grid of one axis: 0, s, 2s, ... and the last index; for every
// index the grid cell to its left and the interpolation weight of the cell's
// right node.
struct AxisGrid {
  std::vector<int> nodes;
  std::vector<int> cell;
  std::vector<float> weight;
};

AxisGrid MakeAxisGrid(int size, int stride) {
  AxisGrid grid;
  for (int i = 0; i < size; i += stride) grid.nodes.push_back(i);
  if (grid.nodes.back() != size - 1) grid.nodes.push_back(size - 1);
  grid.cell.resize(size);
  grid.weight.resize(size);
  int c = 0;
  for (int i = 0; i < size; ++i) {
    while (c + 1 < static_cast<int>(grid.nodes.size()) - 1 &&
           grid.nodes[c + 1] <= i)
      ++c;
    if (grid.nodes.size() == 1) {
      grid.cell[i] = 0;
      grid.weight[i] = 0.0f;
      continue;
    }
    grid.cell[i] = c;
    grid.weight[i] = static_cast<float>(i - grid.nodes[c]) /
                     static_cast<float>(grid.nodes[c + 1] - grid.nodes[c]);
  }
  return grid;
}

}  // namespace

double LensValidRadius(const Camera& camera) {
  if (camera.distortion == Distortion::kNone) return kInfinity;
  double corner_radius = 0.0;
  const double us[] = {0.0, camera.width - 1.0};
  const double vs[] = {0.0, camera.height - 1.0};
  for (double u : us) {
    for (double v : vs) {
      Eigen::Vector2d normalized = camera.UndistortPixel(Eigen::Vector2d(u, v));
      if (!normalized.allFinite()) {
        normalized = Eigen::Vector2d((u - camera.cx) / camera.fx,
                                     (v - camera.cy) / camera.fy);
      }
      corner_radius = std::max(corner_radius, normalized.norm());
    }
  }
  // d/dr [r (1 + k1 r² + k2 r⁴ + k3 r⁶)] = 1 + 3 k1 r² + 5 k2 r⁴ + 7 k3 r⁶ must
  // stay > 0.
  const double limit = 1.5 * corner_radius;
  constexpr int kSteps = 4000;
  for (int i = 1; i <= kSteps; ++i) {
    const double r = limit * i / kSteps;
    const double r2 = r * r;
    const double slope =
        1.0 +
        r2 * (3.0 * camera.k1 + r2 * (5.0 * camera.k2 + r2 * 7.0 * camera.k3));
    if (!(slope > 0.0)) return limit * (i - 1) / kSteps;
  }
  return limit;
}

// The cost of a fusion is linear in depth_samples (about 0.5 ms per sample per frame on the
// builtin dataset): 2000, ten times the default, bounds it to about a second per frame.
constexpr int kMaxDepthSamples = 2000;

absl::StatusOr<FusionOptions> FusionOptions::FromConfig(
    const ConfigNode& node) {
  FusionOptions options;
  std::string type;
  if (!node.Has("type")) return node.MissingKey("type");
  ORPOSE_RETURN_IF_ERROR(node.GetEnum("type", TypeNames(), &type));
  if (type == "none") {
    options.type = Type::kNone;
  } else if (type == "orn_same_view") {
    options.type = Type::kOrnSameView;
  } else {
    options.type = Type::kOrnCrossView;
  }
  if (node.Has("lambda")) {
    ORPOSE_RETURN_IF_ERROR(
        node.GetInRange("lambda", 0.0, 1.0, &options.lambda));
  }
  if (node.Has("depth_samples")) {
    ORPOSE_RETURN_IF_ERROR(
        node.GetInRange("depth_samples", 2, kMaxDepthSamples, &options.depth_samples));
  }
  if (node.Has("depth_range_mm")) {
    std::vector<double> range;
    ORPOSE_RETURN_IF_ERROR(node.Get("depth_range_mm", &range));
    if (range.size() != 2) {
      return node.Error(
          "depth_range_mm",
          absl::StrCat("expected [min, max] (two numbers, mm), found ",
                       range.size(), " values"));
    }
    if (!(std::isfinite(range[0]) && std::isfinite(range[1]) &&
          range[0] > 0.0 && range[1] > range[0])) {
      return node.Error(
          "depth_range_mm",
          absl::StrFormat("expected 0 < min < max (finite, mm), found [%g, %g]",
                          range[0], range[1]));
    }
    options.depth_min_mm = range[0];
    options.depth_max_mm = range[1];
  }
  if (node.Has("stride")) {
    ORPOSE_RETURN_IF_ERROR(node.GetInRange("stride", 1, 64, &options.stride));
  }
  std::string sampling = "bilinear";
  ORPOSE_RETURN_IF_ERROR(node.GetEnum("sampling", {"bilinear", "nearest"}, &sampling));
  options.sampling =
      sampling == "nearest" ? Sampling::kNearest : Sampling::kBilinear;
  if (node.Has("depths")) {
    std::string preset;
    ORPOSE_RETURN_IF_ERROR(node.GetEnum("depths", {"authors"}, &preset));
    if (node.Has("depth_samples") || node.Has("depth_range_mm")) {
      return node.Error("depths",
                        "a preset of depth_samples and depth_range_mm; give "
                        "either the preset or those two");
    }
    options.depth_samples = 100;
    options.depth_min_mm = std::pow(10.0, 2.7);
    options.depth_max_mm = std::pow(10.0, 3.9);
  }
  ORPOSE_RETURN_IF_ERROR(node.CheckNoUnknownKeys());
  return options;
}

absl::Status FusionOptions::Validate() const {
  if (!(lambda >= 0.0 && lambda <= 1.0)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "fusion.lambda: expected a number in [0, 1], found %g", lambda));
  }
  if (depth_samples < 2 || depth_samples > kMaxDepthSamples) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "fusion.depth_samples: expected an integer in [2, %d], found %d",
        kMaxDepthSamples, depth_samples));
  }
  if (!(std::isfinite(depth_min_mm) && std::isfinite(depth_max_mm) &&
        depth_min_mm > 0.0 && depth_max_mm > depth_min_mm)) {
    return absl::InvalidArgumentError(
        absl::StrFormat("fusion.depth_range_mm: expected 0 < min < max "
                        "(finite, mm), found [%g, %g]",
                        depth_min_mm, depth_max_mm));
  }
  if (stride < 1) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "fusion.stride: expected an integer >= 1, found %d", stride));
  }
  return absl::OkStatus();
}

const std::vector<std::string>& FusionOptions::TypeNames() {
  static const std::vector<std::string> kNames = {"none", "orn_same_view", "orn_cross_view"};
  return kNames;
}

std::string FusionOptions::TypeName() const {
  switch (type) {
    case Type::kNone:
      return "none";
    case Type::kOrnSameView:
      return "orn_same_view";
    case Type::kOrnCrossView:
      return "orn_cross_view";
  }
  return "none";
}

// ---------------------------------------------------------------------------------------
// The direct evaluation.

absl::Status FuseHeatmapsDirect(const FusionOptions& options,
                                const Skeleton& skeleton,
                                const std::vector<Camera>& cameras,
                                const std::vector<double>& bone_lengths_mm,
                                const ImuDirections& imu_directions,
                                HeatmapStack* heatmaps) {
  ORPOSE_RETURN_IF_ERROR(ValidateInputs(
      options, skeleton, cameras, bone_lengths_mm, imu_directions, heatmaps));
  if (options.type == FusionOptions::Type::kNone) return absl::OkStatus();
  std::vector<int> terms_per_joint;
  const std::vector<FusionTerm> terms =
      MakeTerms(skeleton, bone_lengths_mm, imu_directions, &terms_per_joint);
  if (terms.empty()) return absl::OkStatus();

  const HeatmapStack original = *heatmaps;
  const int num_views = heatmaps->views(), width = heatmaps->width(),
            height = heatmaps->height();
  const size_t pixels = static_cast<size_t>(width) * height;
  const std::vector<double> depths = LogUniformDepths(options);
  std::vector<double> valid_radius2(num_views);
  for (int v = 0; v < num_views; ++v) {
    const double r = LensValidRadius(cameras[v]);
    valid_radius2[v] = r * r;
  }
  std::vector<float> term_sum(
      static_cast<size_t>(num_views) * heatmaps->joints() * pixels, 0.0f);
  const bool cross_view = options.type == FusionOptions::Type::kOrnCrossView;
  const bool nearest = options.sampling == FusionOptions::Sampling::kNearest;
  for (int u = 0; u < num_views; ++u) {
    const Camera& source = cameras[u];
    for (int y = 0; y < height; ++y) {
      for (int x = 0; x < width; ++x) {
        const Eigen::Vector2d pixel_in_image =
            original.HeatmapToImage(u, Eigen::Vector2d(x, y));
        const Eigen::Vector2d normalized =
            source.UndistortPixel(pixel_in_image);
        if (!normalized.allFinite()) continue;  // no ray: every sample is 0
        const Eigen::Vector3d ray_in_world =
            source.cam_from_world.transpose() *
            Eigen::Vector3d(normalized.x(), normalized.y(), 1.0);
        for (const FusionTerm& term : terms) {
          double sum = 0.0;
          int targets = 0;
          for (int v = 0; v < num_views; ++v) {
            if (!cross_view && v != u) continue;
            ++targets;
            double best = -kInfinity;
            for (double depth : depths) {
              const Eigen::Vector3d q = source.center_in_world +
                                        depth * ray_in_world + term.offset_mm;
              const Eigen::Vector3d q_in_cam = cameras[v].PointInCam(q);
              double value = 0.0;
              if (q_in_cam.z() >= Camera::kMinDepthMm &&
                  q_in_cam.head<2>().squaredNorm() <=
                      valid_radius2[v] * q_in_cam.z() * q_in_cam.z()) {
                const std::optional<Eigen::Vector2d> projected =
                    cameras[v].Project(q);
                if (projected) {
                  value = nearest ? SampleNearest(original, v, term.source_joint,
                                                  *projected)
                                  : original.SampleImage(v, term.source_joint,
                                                         *projected);
                }
              }
              best = std::max(best, value);
            }
            sum += best;
          }
          term_sum[(static_cast<size_t>(u) * heatmaps->joints() +
                    term.target_joint) *
                       pixels +
                   static_cast<size_t>(y) * width + x] +=
              static_cast<float>(sum / targets);
        }
      }
    }
  }
  Blend(options, terms_per_joint, term_sum, heatmaps);
  return absl::OkStatus();
}

// ---------------------------------------------------------------------------------------
// The fast path.
//
// For source view u, target view v and a term with offset t, the samples of
// pixel Y are, in camera v,  m_k = a + d_k b,  with a = R_v (C_u − C_v + t)
// (per frame and term) and b = R_v R_uᵀ (x, y, 1) (per pixel). Every constraint
// that makes a sample land in the target map — z ≥ 1 mm and four half-planes
// n·(m_x/m_z, m_y/m_z) ≤ c bounding the crop's region in undistorted normalised
// coordinates — is linear in d_k:  d_k (n·b_xy − c b_z) ≤ c a_z − n·a_xy.  So
// the samples that can be non-zero form one index interval, computed per ray
// from per-pixel and per-term factors; only those samples are projected
// (exactly, with the full lens model) and sampled. The samples outside the
// interval are exactly 0.

namespace {

using fusion_internal::kNumHalfPlanes;
using fusion_internal::SpanInputs;

// An open region of a heatmap outside which its bilinear samples are exactly 0:
// the octagon x0 < x < x1, y0 < y < y1, s0 < x + y < s1, t0 < x − y < t1.
struct Region {
  double x0, y0, x1, y1, s0, s1, t0, t1;
};

// The outward unit normals n_h of the octagon's sides in heatmap coordinates:
// y > y0, x < x1, y < y1, x > x0, x + y < s1, x + y > s0, x − y < t1,
// x − y > t0.
const std::array<Eigen::Vector2d, kNumHalfPlanes> kHeatmapNormals = {
    Eigen::Vector2d(0.0, -1.0),
    Eigen::Vector2d(1.0, 0.0),
    Eigen::Vector2d(0.0, 1.0),
    Eigen::Vector2d(-1.0, 0.0),
    Eigen::Vector2d(M_SQRT1_2, M_SQRT1_2),
    Eigen::Vector2d(-M_SQRT1_2, -M_SQRT1_2),
    Eigen::Vector2d(M_SQRT1_2, -M_SQRT1_2),
    Eigen::Vector2d(-M_SQRT1_2, M_SQRT1_2)};

// Projection of camera-frame points into one target heatmap, in float, and the
// directions of the half-planes that bound a heatmap octagon's region in
// undistorted normalised coordinates.
struct TargetView {
  fusion_internal::KernelView kernel;
  Eigen::Matrix<double, 2, 3> heatmap_from_distorted;  // G
  double valid_radius = kInfinity;
  // distorted normalised = D (heatmap − g).
  Eigen::Matrix2d distorted_from_heatmap = Eigen::Matrix2d::Identity();
  Eigen::Vector2d heatmap_offset = Eigen::Vector2d::Zero();
  // Outward unit normals, in distorted normalised coordinates, of the
  // half-planes n_h·h ≤ c of heatmap coordinates h that bound an octagon (see
  // Region): n = Dᵀ-image of n_h, normalised.
  std::array<Eigen::Vector2d, kNumHalfPlanes> normals;
  std::array<std::array<float, 2>, kNumHalfPlanes> normals_f;
};

// What a view's geometry was computed from; the cache key.
struct ViewKey {
  Affine2d heatmap_from_image = Affine2d::Zero();
  Eigen::Matrix3d cam_from_world = Eigen::Matrix3d::Zero();
  Eigen::Vector3d center_in_world = Eigen::Vector3d::Zero();
  std::array<double, 9> intrinsics{};  // fx fy cx cy k1 k2 k3 p1 p2
  Distortion distortion = Distortion::kNone;
  int width = 0, height = 0, image_width = 0, image_height = 0, stride = 0;

  static ViewKey Of(const Camera& camera, const Affine2d& affine, int width,
                    int height, int stride) {
    ViewKey key;
    key.heatmap_from_image = affine;
    key.cam_from_world = camera.cam_from_world;
    key.center_in_world = camera.center_in_world;
    key.intrinsics = {camera.fx, camera.fy, camera.cx, camera.cy, camera.k1,
                      camera.k2, camera.k3, camera.p1, camera.p2};
    key.distortion = camera.distortion;
    key.width = width;
    key.height = height;
    key.image_width = camera.width;
    key.image_height = camera.height;
    key.stride = stride;
    return key;
  }
  bool operator==(const ViewKey& o) const {
    return heatmap_from_image == o.heatmap_from_image &&
           cam_from_world == o.cam_from_world &&
           center_in_world == o.center_in_world && intrinsics == o.intrinsics &&
           distortion == o.distortion && width == o.width &&
           height == o.height && image_width == o.image_width &&
           image_height == o.image_height && stride == o.stride;
  }
};

// Per view: its role as a target and, as a source, the undistorted normalised
// coordinates of the evaluation pixels (NaN when the undistortion fails).
struct ViewGeometry {
  ViewKey key;
  bool valid = false;
  TargetView target;
  std::vector<float> ray_x, ray_y;  // per evaluation pixel
  std::vector<uint8_t> has_ray;
};

TargetView MakeTargetView(const Camera& camera,
                          const Affine2d& heatmap_from_image, int width,
                          int height) {
  TargetView view;
  fusion_internal::KernelView& kernel = view.kernel;
  kernel.width = width;
  kernel.height = height;
  kernel.distortion = camera.distortion;
  kernel.k1 = static_cast<float>(camera.k1);
  kernel.k2 = static_cast<float>(camera.k2);
  kernel.k3 = static_cast<float>(camera.k3);
  kernel.p1 = static_cast<float>(camera.p1);
  kernel.p2 = static_cast<float>(camera.p2);
  view.valid_radius = LensValidRadius(camera);
  kernel.valid_radius2 =
      std::isfinite(view.valid_radius)
          ? static_cast<float>(view.valid_radius * view.valid_radius)
          : std::numeric_limits<float>::infinity();
  // heatmap = A (fx x' + cx, fy y' + cy) + a.
  const Eigen::Matrix2d a = heatmap_from_image.leftCols<2>();
  const Eigen::Vector2d offset = heatmap_from_image.col(2);
  Eigen::Matrix<double, 2, 3> g;
  g.col(0) = a.col(0) * camera.fx;
  g.col(1) = a.col(1) * camera.fy;
  g.col(2) = a * Eigen::Vector2d(camera.cx, camera.cy) + offset;
  kernel.heatmap_from_distorted = {
      static_cast<float>(g(0, 0)), static_cast<float>(g(0, 1)),
      static_cast<float>(g(0, 2)), static_cast<float>(g(1, 0)),
      static_cast<float>(g(1, 1)), static_cast<float>(g(1, 2))};
  view.heatmap_from_distorted = g;
  view.distorted_from_heatmap = g.leftCols<2>().inverse();
  view.heatmap_offset = g.col(2);
  // n_h·h ≤ c ⇔ (G_linᵀ n_h)·x' ≤ c − n_h·g for h = G_lin x' + g.
  for (int i = 0; i < kNumHalfPlanes; ++i) {
    const Eigen::Vector2d normal =
        (g.leftCols<2>().transpose() * kHeatmapNormals[i]).normalized();
    view.normals[i] = normal;
    view.normals_f[i] = {static_cast<float>(normal.x()),
                         static_cast<float>(normal.y())};
  }
  return view;
}

// The heatmap vertices of a region's octagon, in order: its box clipped by the
// four diagonal half-planes.
std::vector<Eigen::Vector2d> RegionPolygon(const Region& region) {
  std::vector<Eigen::Vector2d> polygon = {{region.x0, region.y0},
                                          {region.x1, region.y0},
                                          {region.x1, region.y1},
                                          {region.x0, region.y1}};
  const std::array<double, 4> bounds = {region.s1, -region.s0, region.t1,
                                        -region.t0};
  for (int i = 0; i < 4; ++i) {
    // Keep n·h ≤ c, n the diagonal normal scaled to (±1, ±1).
    const Eigen::Vector2d n = kHeatmapNormals[4 + i] * std::sqrt(2.0);
    const double c = bounds[i];
    std::vector<Eigen::Vector2d> clipped;
    for (size_t k = 0; k < polygon.size(); ++k) {
      const Eigen::Vector2d& p = polygon[k];
      const Eigen::Vector2d& q = polygon[(k + 1) % polygon.size()];
      const double fp = n.dot(p) - c, fq = n.dot(q) - c;
      if (fp <= 0.0) clipped.push_back(p);
      if ((fp < 0.0 && fq > 0.0) || (fp > 0.0 && fq < 0.0))
        clipped.push_back(p + (q - p) * (fp / (fp - fq)));
    }
    polygon = clipped;
  }
  return polygon;
}

// Offsets c of the half-planes n_i·m ≤ c_i (m undistorted normalised) that
// contain every m whose projection falls in the region's octagon. Without
// distortion the region is the octagon's image itself (exact: each offset goes
// through its outermost vertex). With distortion the region is bounded by the
// undistorted octagon boundary: the offsets go through the outermost of
// `samples_per_edge` undistorted boundary points per edge, plus a margin for
// the curvature between them; if the boundary leaves the lens model's valid
// radius, the valid disk bounds the region instead (every sample checks the
// radius).
using RegionOffsets = std::array<float, kNumHalfPlanes>;
RegionOffsets OctagonOffsets(const Camera& camera, const TargetView& view,
                             const Region& region, int samples_per_edge) {
  std::vector<Eigen::Vector2d> corners = RegionPolygon(region);
  for (Eigen::Vector2d& corner : corners)
    corner = view.distorted_from_heatmap * (corner - view.heatmap_offset);
  std::array<double, kNumHalfPlanes> offsets;
  offsets.fill(-kInfinity);
  if (camera.distortion == Distortion::kNone) {
    for (int i = 0; i < kNumHalfPlanes; ++i) {
      for (const Eigen::Vector2d& corner : corners) {
        offsets[i] = std::max(offsets[i], view.normals[i].dot(corner));
      }
    }
  } else {
    bool inside_valid_radius = true;
    double extent = 0.0;
    const size_t num_corners = corners.size();
    for (size_t e = 0; e < num_corners && inside_valid_radius; ++e) {
      for (int s = 0; s < samples_per_edge; ++s) {
        const Eigen::Vector2d distorted =
            corners[e] + (corners[(e + 1) % num_corners] - corners[e]) *
                             (static_cast<double>(s) / samples_per_edge);
        const Eigen::Vector2d pixel(camera.fx * distorted.x() + camera.cx,
                                    camera.fy * distorted.y() + camera.cy);
        const Eigen::Vector2d undistorted = camera.UndistortPixel(pixel);
        if (!undistorted.allFinite() ||
            undistorted.norm() > view.valid_radius) {
          inside_valid_radius = false;
          break;
        }
        extent = std::max(extent, undistorted.norm());
        for (int i = 0; i < kNumHalfPlanes; ++i) {
          offsets[i] = std::max(offsets[i], view.normals[i].dot(undistorted));
        }
      }
    }
    for (int i = 0; i < kNumHalfPlanes; ++i) {
      offsets[i] = inside_valid_radius ? offsets[i] + 1e-3 * (extent + 1e-3)
                                       : view.valid_radius * 1.0001;
    }
  }
  RegionOffsets result;
  for (int i = 0; i < kNumHalfPlanes; ++i)
    result[i] = static_cast<float>(offsets[i]);
  return result;
}

// The scalar reference of the vector kernels (fusion_kernels.h): the maximum of
// the samples k0..k1 of one ray (−inf when k0 > k1); a sample outside the map
// or that does not project is 0. Without distortion a and b are given in G
// coordinates (see fusion_internal::SampleRay).
template <Distortion kDistortion>
float SampleSpanScalar(const fusion_internal::KernelView& view,
                       const float* padded_map, const float* depths, int k0,
                       int k1, float ax, float ay, float az, float bx, float by,
                       float bz) {
  const std::array<float, 6>& g = view.heatmap_from_distorted;
  const float max_x = static_cast<float>(view.width),
              max_y = static_cast<float>(view.height);
  const int stride = view.width + 2;
  float best = -std::numeric_limits<float>::infinity();
  for (int k = k0; k <= k1; ++k) {
    const float d = depths[k];
    const float mz = az + d * bz;
    if (!(mz >= static_cast<float>(Camera::kMinDepthMm))) {
      best = std::max(best, 0.0f);
      continue;
    }
    const float inv_z = 1.0f / mz;
    float x = (ax + d * bx) * inv_z;
    float y = (ay + d * by) * inv_z;
    float hx = x, hy = y;  // without distortion: a and b are in G coordinates
    if constexpr (kDistortion != Distortion::kNone) {
      const float r2 = x * x + y * y;
      if (!(r2 <= view.valid_radius2)) {
        best = std::max(best, 0.0f);
        continue;
      }
      const float radial =
          1.0f + r2 * (view.k1 + r2 * (view.k2 + r2 * view.k3));
      float xd, yd;
      if constexpr (kDistortion == Distortion::kOpenCv) {
        xd =
            x * radial + 2.0f * view.p1 * x * y + view.p2 * (r2 + 2.0f * x * x);
        yd =
            y * radial + view.p1 * (r2 + 2.0f * y * y) + 2.0f * view.p2 * x * y;
      } else {
        const float tangential = view.p1 * y + view.p2 * x;
        xd = x * (radial + tangential) + view.p2 * r2;
        yd = y * (radial + tangential) + view.p1 * r2;
      }
      hx = g[0] * xd + g[1] * yd + g[2];
      hy = g[3] * xd + g[4] * yd + g[5];
    }
    if (!(hx > -1.0f && hx < max_x && hy > -1.0f && hy < max_y)) {
      best = std::max(best, 0.0f);
      continue;
    }
    if (view.nearest) {
      // The pixel (nearbyint(hx), nearbyint(hy)), at (row + 1, col + 1) of the
      // padded map; its zero border is "outside".
      const int col = static_cast<int>(std::nearbyint(hx)) + 1;
      const int row = static_cast<int>(std::nearbyint(hy)) + 1;
      best = std::max(best, padded_map[row * stride + col]);
      continue;
    }
    // Padded map: index (row + 1, col + 1); hx + 1 > 0 so truncation is floor.
    const float px = hx + 1.0f, py = hy + 1.0f;
    const int cx = static_cast<int>(px), cy = static_cast<int>(py);
    const float wx = px - cx, wy = py - cy;
    const float* cell = padded_map + cy * stride + cx;
    const float top = cell[0] + wx * (cell[1] - cell[0]);
    const float bottom = cell[stride] + wx * (cell[stride + 1] - cell[stride]);
    best = std::max(best, top + wy * (bottom - top));
  }
  return best;
}

// The scalar reference of fusion_internal::RaySpans: the sample span [k0, k1]
// of every entry of one ray (k0 > k1: no sample can be non-zero). Each
// constraint d·α ≤ β (α = n·b_xy − c b_z) lowers h (α > 0) or raises l
// (α < 0); α = 0 with β < 0 admits no depth. The samples whose index is in
// [index(l) − e, index(h) + e], e the error bound of the approximate log, are
// the span. Returns the number of entries with a non-empty span, listed in
// `active`.
int RaySpansScalar(const SpanInputs& in, int num_entries, int* k0, int* k1,
                   int* active) {
  int num_active = 0;
  for (int n = 0; n < num_entries; ++n) {
    float l = in.depth_min, h = in.depth_max;
    bool none = false;
    const auto apply = [&](float alpha, float beta) {
      const float ratio = beta / alpha;
      h = alpha > 0.0f && ratio < h ? ratio : h;
      l = alpha < 0.0f && l < ratio ? ratio : l;
      none = none || (alpha == 0.0f && beta < 0.0f);
    };
    apply(-in.bz, in.az1[n]);
    for (int i = 0; i < kNumHalfPlanes; ++i)
      apply(in.normal_dot_b[i] - in.c[i][n] * in.bz, in.beta[i][n]);
    const float first =
        std::ceil((ApproxLog2(l) - in.log2_depth_min) * in.index_per_log2 -
                  in.index_error);
    const float last =
        std::floor((ApproxLog2(h) - in.log2_depth_min) * in.index_per_log2 +
                   in.index_error);
    // Clamped in float: exact, the bounds are integers below 2^24.
    const float first_clamped = first > 0.0f ? first : 0.0f;
    const float last_clamped = last < in.last_index ? last : in.last_index;
    const bool empty = none || !(l <= h);
    k0[n] = empty ? 1 : static_cast<int>(first_clamped);
    k1[n] = empty ? 0 : static_cast<int>(last_clamped);
    if (k0[n] <= k1[n]) active[num_active++] = n;
  }
  return num_active;
}

// The scalar reference of fusion_internal::SampleRay: per active entry, the
// maximum of its span.
template <Distortion kDistortion>
void SampleRayScalarOf(const fusion_internal::KernelView& view,
                       const float* maps, const float* depths,
                       const fusion_internal::RayTerms& terms, const int* k0,
                       const int* k1, const int* active, int num_active,
                       float bx, float by, float bz, float* best) {
  for (int s = 0; s < num_active; ++s) {
    const int n = active[s], t = terms.entry_term[n];
    best[s] = SampleSpanScalar<kDistortion>(
        view, maps + terms.map_offset[t], depths, k0[n], k1[n], terms.ax[t],
        terms.ay[t], terms.az[t], bx, by, bz);
  }
}

void SampleRayScalar(const fusion_internal::KernelView& view, const float* maps,
                     const float* depths,
                     const fusion_internal::RayTerms& terms, const int* k0,
                     const int* k1, const int* active, int num_active, float bx,
                     float by, float bz, float* best) {
  switch (view.distortion) {
    case Distortion::kNone:
      return SampleRayScalarOf<Distortion::kNone>(view, maps, depths, terms, k0,
                                                  k1, active, num_active, bx,
                                                  by, bz, best);
    case Distortion::kOpenCv:
      return SampleRayScalarOf<Distortion::kOpenCv>(view, maps, depths, terms,
                                                    k0, k1, active, num_active,
                                                    bx, by, bz, best);
    case Distortion::kH36m:
      return SampleRayScalarOf<Distortion::kH36m>(view, maps, depths, terms, k0,
                                                  k1, active, num_active, bx,
                                                  by, bz, best);
  }
}

// The regions outside which the bilinear samples of a map are exactly 0: per
// 8-connected group of non-zero pixels (p_x, p_y), the octagon of the open
// squares |x − p_x| < 1, |y − p_y| < 1 around them (the bounds of p_x, p_y,
// p_x + p_y and p_x − p_y widened by 1, 1, 2 and 2); overlapping ones merged
// (bound by bound), at most `max_regions` (the closest merged first).
std::vector<Region> NonZeroRegions(const float* map, int width, int height,
                                   int max_regions, std::vector<int>* labels,
                                   std::vector<int>* stack) {
  std::vector<Region> regions;
  labels->assign(static_cast<size_t>(width) * height, -1);
  for (int start = 0; start < width * height; ++start) {
    if (map[start] == 0.0f || (*labels)[start] >= 0) continue;
    const int label = static_cast<int>(regions.size());
    Region r{1e9, 1e9, -1e9, -1e9, 1e9, -1e9, 1e9, -1e9};
    stack->clear();
    stack->push_back(start);
    (*labels)[start] = label;
    while (!stack->empty()) {
      const int p = stack->back();
      stack->pop_back();
      const int px = p % width, py = p / width;
      r.x0 = std::min<double>(r.x0, px);
      r.x1 = std::max<double>(r.x1, px);
      r.y0 = std::min<double>(r.y0, py);
      r.y1 = std::max<double>(r.y1, py);
      r.s0 = std::min<double>(r.s0, px + py);
      r.s1 = std::max<double>(r.s1, px + py);
      r.t0 = std::min<double>(r.t0, px - py);
      r.t1 = std::max<double>(r.t1, px - py);
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const int qx = px + dx, qy = py + dy;
          if (qx < 0 || qy < 0 || qx >= width || qy >= height) continue;
          const int q = qy * width + qx;
          if (map[q] == 0.0f || (*labels)[q] >= 0) continue;
          (*labels)[q] = label;
          stack->push_back(q);
        }
      }
    }
    regions.push_back({r.x0 - 1.0, r.y0 - 1.0, r.x1 + 1.0, r.y1 + 1.0,
                       r.s0 - 2.0, r.s1 + 2.0, r.t0 - 2.0, r.t1 + 2.0});
  }
  auto merged = [](const Region& a, const Region& b) {
    return Region{std::min(a.x0, b.x0), std::min(a.y0, b.y0),
                  std::max(a.x1, b.x1), std::max(a.y1, b.y1),
                  std::min(a.s0, b.s0), std::max(a.s1, b.s1),
                  std::min(a.t0, b.t0), std::max(a.t1, b.t1)};
  };
  auto area = [](const Region& a) { return (a.x1 - a.x0) * (a.y1 - a.y0); };
  std::vector<Region>& boxes = regions;
  const int max_boxes = max_regions;
  bool changed = true;
  while (changed) {
    changed = false;
    for (size_t i = 0; i < boxes.size() && !changed; ++i) {
      for (size_t j = i + 1; j < boxes.size() && !changed; ++j) {
        const Region& a = boxes[i];
        const Region& b = boxes[j];
        const bool overlap =
            a.x0 < b.x1 && b.x0 < a.x1 && a.y0 < b.y1 && b.y0 < a.y1;
        const bool too_many = static_cast<int>(boxes.size()) > max_boxes;
        if (!overlap && !too_many) continue;
        if (too_many && !overlap) {
          // The pair whose union is smallest.
          double best_area = std::numeric_limits<double>::infinity();
          size_t bi = 0, bj = 1;
          for (size_t m = 0; m < boxes.size(); ++m) {
            for (size_t n = m + 1; n < boxes.size(); ++n) {
              const double union_area = area(merged(boxes[m], boxes[n]));
              if (union_area < best_area) {
                best_area = union_area;
                bi = m;
                bj = n;
              }
            }
          }
          boxes[bi] = merged(boxes[bi], boxes[bj]);
          boxes.erase(boxes.begin() + bj);
        } else {
          boxes[i] = merged(a, b);
          boxes.erase(boxes.begin() + j);
        }
        changed = true;
      }
    }
  }
  return regions;
}

}  // namespace

namespace fusion_internal {

void SampleRayReference(const KernelView& view, const float* maps,
                        const float* depths, const RayTerms& terms,
                        const int* k0, const int* k1, const int* active,
                        int num_active, float bx, float by, float bz,
                        float* best) {
  SampleRayScalar(view, maps, depths, terms, k0, k1, active, num_active, bx, by,
                  bz, best);
}

}  // namespace fusion_internal

struct HeatmapFuser::Impl {
  std::vector<ViewGeometry> views;
  std::vector<float> padded;    // [V][J][(H+2)(W+2)], zero border
  std::vector<float> term_sum;  // [V][J][evaluation pixels]
  std::vector<float> depths;
  std::vector<float> full_sum;  // [V][J][H·W] when stride > 1
  fusion_internal::PackedSamples packed;
  std::vector<float> pixel_sum;  // [evaluation pixels][J], one source view
  AxisGrid grid_x, grid_y;
  int grid_width = -1, grid_height = -1, grid_stride = -1;
};

HeatmapFuser::HeatmapFuser(const FusionOptions& options)
    : options_(options), impl_(new Impl) {}
HeatmapFuser::~HeatmapFuser() { delete impl_; }
HeatmapFuser::HeatmapFuser(HeatmapFuser&& other) noexcept
    : options_(other.options_), impl_(other.impl_) {
  other.impl_ = nullptr;
}
HeatmapFuser& HeatmapFuser::operator=(HeatmapFuser&& other) noexcept {
  if (this != &other) {
    delete impl_;
    options_ = other.options_;
    impl_ = other.impl_;
    other.impl_ = nullptr;
  }
  return *this;
}

absl::Status HeatmapFuser::Fuse(const Skeleton& skeleton,
                                const std::vector<Camera>& cameras,
                                const std::vector<double>& bone_lengths_mm,
                                const ImuDirections& imu_directions,
                                HeatmapStack* heatmaps) {
  ORPOSE_RETURN_IF_ERROR(ValidateInputs(
      options_, skeleton, cameras, bone_lengths_mm, imu_directions, heatmaps));
  if (options_.type == FusionOptions::Type::kNone) return absl::OkStatus();
  if (impl_ == nullptr) impl_ = new Impl;
  Impl& s = *impl_;
  std::vector<int> terms_per_joint;
  const std::vector<FusionTerm> terms =
      MakeTerms(skeleton, bone_lengths_mm, imu_directions, &terms_per_joint);
  if (terms.empty()) return absl::OkStatus();

  const int num_views = heatmaps->views(), num_joints = heatmaps->joints();
  const int width = heatmaps->width(), height = heatmaps->height();
  const int K = options_.depth_samples;

  // The depth table, padded with copies of the last depth for the vector
  // kernels, and the evaluation grid.
  if (static_cast<int>(s.depths.size()) != K + fusion_internal::kMaxLanes ||
      s.depths.front() != static_cast<float>(options_.depth_min_mm) ||
      s.depths.back() != static_cast<float>(options_.depth_max_mm)) {
    const std::vector<double> depths = LogUniformDepths(options_);
    s.depths.assign(depths.begin(), depths.end());
    s.depths.resize(K + fusion_internal::kMaxLanes, s.depths.back());
  }
  const float log2_depth_min =
      std::log2(static_cast<float>(options_.depth_min_mm));
  const float index_per_log2 = static_cast<float>(
      (K - 1) / std::log2(options_.depth_max_mm / options_.depth_min_mm));
  // The index error of the approximate log (plus float rounding): each interval
  // is widened by it on both sides before rounding outwards.
  const float index_error =
      fusion_internal::kApproxLog2Error * index_per_log2 + 1e-2f;
  if (s.grid_width != width || s.grid_height != height ||
      s.grid_stride != options_.stride) {
    s.grid_x = MakeAxisGrid(width, options_.stride);
    s.grid_y = MakeAxisGrid(height, options_.stride);
    s.grid_width = width;
    s.grid_height = height;
    s.grid_stride = options_.stride;
  }
  const int eval_width = static_cast<int>(s.grid_x.nodes.size());
  const int eval_height = static_cast<int>(s.grid_y.nodes.size());
  const size_t eval_pixels = static_cast<size_t>(eval_width) * eval_height;

  // Per-view geometry, recomputed only when the camera or the crop changed.
  s.views.resize(num_views);
  for (int v = 0; v < num_views; ++v) {
    const ViewKey key = ViewKey::Of(cameras[v], heatmaps->heatmap_from_image(v),
                                    width, height, options_.stride);
    ViewGeometry& view = s.views[v];
    if (view.valid && view.key == key) continue;
    view.key = key;
    view.target = MakeTargetView(cameras[v], heatmaps->heatmap_from_image(v),
                                 width, height);
    view.target.kernel.nearest =
        options_.sampling == FusionOptions::Sampling::kNearest;
    view.ray_x.resize(eval_pixels);
    view.ray_y.resize(eval_pixels);
    view.has_ray.resize(eval_pixels);
    for (int ey = 0; ey < eval_height; ++ey) {
      for (int ex = 0; ex < eval_width; ++ex) {
        const size_t e = static_cast<size_t>(ey) * eval_width + ex;
        const Eigen::Vector2d pixel_in_image = heatmaps->HeatmapToImage(
            v, Eigen::Vector2d(s.grid_x.nodes[ex], s.grid_y.nodes[ey]));
        const Eigen::Vector2d normalized =
            cameras[v].UndistortPixel(pixel_in_image);
        view.has_ray[e] = normalized.allFinite();
        view.ray_x[e] = static_cast<float>(normalized.x());
        view.ray_y[e] = static_cast<float>(normalized.y());
      }
    }
    view.valid = true;
  }

  // Zero-padded copies of the input maps (H2 is always the input).
  const int padded_width = width + 2;
  const size_t padded_size = static_cast<size_t>(padded_width) * (height + 2);
  s.padded.assign(static_cast<size_t>(num_views) * num_joints * padded_size,
                  0.0f);
  std::vector<bool> is_source(num_joints, false);
  for (const FusionTerm& term : terms) is_source[term.source_joint] = true;
  for (int v = 0; v < num_views; ++v) {
    for (int j = 0; j < num_joints; ++j) {
      if (!is_source[j]) continue;
      float* padded = s.padded.data() +
                      (static_cast<size_t>(v) * num_joints + j) * padded_size;
      const float* map = heatmaps->map(v, j);
      for (int y = 0; y < height; ++y) {
        std::memcpy(padded + (y + 1) * padded_width + 1,
                    map + static_cast<size_t>(y) * width,
                    sizeof(float) * width);
      }
    }
  }
  s.term_sum.assign(static_cast<size_t>(num_views) * num_joints * eval_pixels,
                    0.0f);

  // Where each source map can be non-zero: bilinear samples are exactly 0
  // outside the regions of NonZeroRegions. The clipping uses those instead of
  // the whole map, which skips exactly-zero samples and changes nothing else.
  constexpr int kMaxBoxes = 4;
  struct MapRegion {
    std::vector<RegionOffsets> box_offsets;  // per box, the offsets c_i
  };
  std::vector<MapRegion> regions(static_cast<size_t>(num_views) * num_joints);
  std::vector<int> labels, stack;
  for (int v = 0; v < num_views; ++v) {
    for (int j = 0; j < num_joints; ++j) {
      if (!is_source[j]) continue;
      MapRegion& region = regions[static_cast<size_t>(v) * num_joints + j];
      for (const Region& box :
           NonZeroRegions(heatmaps->map(v, j), width, height, kMaxBoxes,
                          &labels, &stack)) {
        const bool large =
            box.x1 - box.x0 > 0.5 * width || box.y1 - box.y0 > 0.5 * height;
        region.box_offsets.push_back(OctagonOffsets(
            cameras[v], s.views[v].target, box, large ? 64 : 12));
      }
    }
  }

  const bool cross_view = options_.type == FusionOptions::Type::kOrnCrossView;
  const int num_terms = static_cast<int>(terms.size());
  // Per term a (in camera v) and the offset of its source map in s.padded.
  std::vector<float> term_ax(num_terms), term_ay(num_terms), term_az(num_terms);
  std::vector<int32_t> term_map(num_terms);
  // Per (term, box) entry, as structure of arrays: a_z − 1 mm, and per
  // half-plane c_i and β_i = c_i a_z − n_i·a_xy, and its term (a term's
  // entries are consecutive). Padded for the vector kernels.
  const int max_entries = num_terms * kMaxBoxes;
  const int padded_entries = max_entries + fusion_internal::kMaxLanes;
  std::vector<float> soa_az1(padded_entries, 0.0f);
  std::vector<int> span_k0(padded_entries), span_k1(padded_entries);
  std::vector<int> entry_term(padded_entries), active(padded_entries);
  std::array<std::vector<float>, kNumHalfPlanes> soa_c, soa_beta;
  for (int i = 0; i < kNumHalfPlanes; ++i) {
    soa_c[i].assign(padded_entries, 0.0f);
    soa_beta[i].assign(padded_entries, 0.0f);
  }
  std::vector<float> best(max_entries);  // per active entry
  fusion_internal::RayTerms ray_terms;
  ray_terms.ax = term_ax.data();
  ray_terms.ay = term_ay.data();
  ray_terms.az = term_az.data();
  ray_terms.map_offset = term_map.data();
  ray_terms.entry_term = entry_term.data();
  const float depth_min = static_cast<float>(options_.depth_min_mm);
  const float depth_max = static_cast<float>(options_.depth_max_mm);
  // The vector kernels index a view's maps in float (exact below 2^23); beyond
  // that (maps over ~700×700 px) the scalar loops run.
  const bool vector_kernels =
      !options_.scalar_reference &&
      static_cast<size_t>(num_joints) * padded_size < (size_t{1} << 23);
  // Σ over terms of T for the source view, [evaluation pixel][J]: a ray's terms
  // add to one cache line.
  s.pixel_sum.resize(eval_pixels * num_joints);
  for (int u = 0; u < num_views; ++u) {
    const Camera& source = cameras[u];
    const ViewGeometry& source_view = s.views[u];
    const int num_targets = cross_view ? num_views : 1;
    const float target_weight = 1.0f / num_targets;
    std::fill(s.pixel_sum.begin(), s.pixel_sum.end(), 0.0f);
    for (int v = 0; v < num_views; ++v) {
      if (!cross_view && v != u) continue;
      const Camera& target = cameras[v];
      const TargetView& view = s.views[v].target;
      const float* maps =
          s.padded.data() + static_cast<size_t>(v) * num_joints * padded_size;
      const bool homogeneous = view.kernel.distortion == Distortion::kNone;
      const std::array<float, 6>& g = view.kernel.heatmap_from_distorted;
      const Eigen::Matrix3f target_from_source =
          (target.cam_from_world * source.cam_from_world.transpose())
              .cast<float>();
      int num_entries = 0;
      for (int t = 0; t < num_terms; ++t) {
        const Eigen::Vector3d a = target.cam_from_world *
                                  (source.center_in_world -
                                   target.center_in_world + terms[t].offset_mm);
        // Without distortion the kernels take (G (a_x, a_y, a_z), a_z).
        const Eigen::Vector2d a_xy =
            homogeneous ? Eigen::Vector2d(view.heatmap_from_distorted * a)
                        : Eigen::Vector2d(a.head<2>());
        term_ax[t] = static_cast<float>(a_xy.x());
        term_ay[t] = static_cast<float>(a_xy.y());
        term_az[t] = static_cast<float>(a.z());
        term_map[t] = static_cast<int32_t>(terms[t].source_joint * padded_size);
        const MapRegion& region = regions[static_cast<size_t>(v) * num_joints +
                                          terms[t].source_joint];
        for (const RegionOffsets& offsets : region.box_offsets) {
          entry_term[num_entries] = t;
          soa_az1[num_entries] =
              static_cast<float>(a.z() - Camera::kMinDepthMm);
          for (int i = 0; i < kNumHalfPlanes; ++i) {
            const Eigen::Vector2d& n = view.normals[i];
            soa_c[i][num_entries] = offsets[i];
            soa_beta[i][num_entries] = static_cast<float>(
                offsets[i] * a.z() - n.x() * a.x() - n.y() * a.y());
          }
          ++num_entries;
        }
      }
      if (num_entries == 0)
        continue;  // every source map all zero: every term gains 0
      SpanInputs span_inputs;
      span_inputs.az1 = soa_az1.data();
      for (int i = 0; i < kNumHalfPlanes; ++i) {
        span_inputs.c[i] = soa_c[i].data();
        span_inputs.beta[i] = soa_beta[i].data();
      }
      span_inputs.depth_min = depth_min;
      span_inputs.depth_max = depth_max;
      span_inputs.log2_depth_min = log2_depth_min;
      span_inputs.index_per_log2 = index_per_log2;
      span_inputs.index_error = index_error;
      span_inputs.last_index = static_cast<float>(K - 1);
      for (size_t e = 0; e < eval_pixels; ++e) {
        if (!source_view.has_ray[e])
          continue;  // every sample 0: the sum gains 0
        const Eigen::Vector3f b =
            target_from_source *
            Eigen::Vector3f(source_view.ray_x[e], source_view.ray_y[e], 1.0f);
        // d·α ≤ β per constraint, α = n·b_xy − c b_z.
        for (int i = 0; i < kNumHalfPlanes; ++i) {
          span_inputs.normal_dot_b[i] =
              view.normals_f[i][0] * b.x() + view.normals_f[i][1] * b.y();
        }
        span_inputs.bz = b.z();
        // Without distortion the kernels take (G b, b_z).
        const float bx =
            homogeneous ? g[0] * b.x() + g[1] * b.y() + g[2] * b.z() : b.x();
        const float by =
            homogeneous ? g[3] * b.x() + g[4] * b.y() + g[5] * b.z() : b.y();
        int num_active;
        if (vector_kernels) {
          num_active = fusion_internal::RaySpans(span_inputs, num_entries,
                                                 span_k0.data(), span_k1.data(),
                                                 active.data());
          if (num_active == 0) continue;  // every sample 0: the sums gain 0
          fusion_internal::SampleRay(view.kernel, maps, s.depths.data(),
                                     ray_terms, span_k0.data(), span_k1.data(),
                                     active.data(), num_active, bx, by, b.z(),
                                     &s.packed, best.data());
        } else {
          num_active = RaySpansScalar(span_inputs, num_entries, span_k0.data(),
                                      span_k1.data(), active.data());
          SampleRayScalar(view.kernel, maps, s.depths.data(), ray_terms,
                          span_k0.data(), span_k1.data(), active.data(),
                          num_active, bx, by, b.z(), best.data());
        }
        // Per term with a non-empty span (the others gain 0): the maximum of
        // its spans; the samples outside them are exactly 0, and 0 enters the
        // maximum unless the spans cover all K samples.
        float* sum = s.pixel_sum.data() + e * num_joints;
        for (int i = 0; i < num_active;) {
          const int t = entry_term[active[i]];
          float term_best = -std::numeric_limits<float>::infinity();
          std::array<std::pair<int, int>, kMaxBoxes> spans;
          int num_spans = 0;
          bool from_first = false;  // does a span start at sample 0?
          for (; i < num_active && entry_term[active[i]] == t; ++i) {
            const int n = active[i];
            term_best = std::max(term_best, best[i]);
            spans[num_spans++] = {span_k0[n], span_k1[n]};
            from_first = from_first || span_k0[n] == 0;
          }
          int covered = 0;  // samples 0 .. covered − 1 are covered
          if (from_first) {
            // Insertion sort by first sample, then the covered prefix.
            for (int a = 1; a < num_spans; ++a) {
              for (int j = a; j > 0 && spans[j].first < spans[j - 1].first;
                   --j) {
                std::swap(spans[j], spans[j - 1]);
              }
            }
            for (int a = 0; a < num_spans && spans[a].first <= covered; ++a) {
              covered = std::max(covered, spans[a].second + 1);
            }
          }
          if (covered < K) term_best = std::max(term_best, 0.0f);
          sum[terms[t].target_joint] += target_weight * term_best;
        }
      }
    }
    for (int j = 0; j < num_joints; ++j) {
      float* out = s.term_sum.data() +
                   (static_cast<size_t>(u) * num_joints + j) * eval_pixels;
      for (size_t e = 0; e < eval_pixels; ++e)
        out[e] = s.pixel_sum[e * num_joints + j];
    }
  }

  // Back to full resolution (a copy when stride is 1), then the blend.
  const size_t pixels = static_cast<size_t>(width) * height;
  if (options_.stride == 1) {
    Blend(options_, terms_per_joint, s.term_sum, heatmaps);
    return absl::OkStatus();
  }
  s.full_sum.assign(static_cast<size_t>(num_views) * num_joints * pixels, 0.0f);
  for (int v = 0; v < num_views; ++v) {
    for (int j = 0; j < num_joints; ++j) {
      if (terms_per_joint[j] == 0) continue;
      const float* coarse =
          s.term_sum.data() +
          (static_cast<size_t>(v) * num_joints + j) * eval_pixels;
      float* full = s.full_sum.data() +
                    (static_cast<size_t>(v) * num_joints + j) * pixels;
      for (int y = 0; y < height; ++y) {
        const int cy = s.grid_y.cell[y];
        const float wy = s.grid_y.weight[y];
        const int cy1 = std::min(cy + 1, eval_height - 1);
        for (int x = 0; x < width; ++x) {
          const int cx = s.grid_x.cell[x];
          const float wx = s.grid_x.weight[x];
          const int cx1 = std::min(cx + 1, eval_width - 1);
          const float top = coarse[cy * eval_width + cx] +
                            wx * (coarse[cy * eval_width + cx1] -
                                  coarse[cy * eval_width + cx]);
          const float bottom = coarse[cy1 * eval_width + cx] +
                               wx * (coarse[cy1 * eval_width + cx1] -
                                     coarse[cy1 * eval_width + cx]);
          full[static_cast<size_t>(y) * width + x] = top + wy * (bottom - top);
        }
      }
    }
  }
  Blend(options_, terms_per_joint, s.full_sum, heatmaps);
  return absl::OkStatus();
}

absl::Status FuseHeatmaps(const FusionOptions& options,
                          const Skeleton& skeleton,
                          const std::vector<Camera>& cameras,
                          const std::vector<double>& bone_lengths_mm,
                          const ImuDirections& imu_directions,
                          HeatmapStack* heatmaps) {
  HeatmapFuser fuser(options);
  return fuser.Fuse(skeleton, cameras, bone_lengths_mm, imu_directions,
                    heatmaps);
}

}  // namespace orpose
