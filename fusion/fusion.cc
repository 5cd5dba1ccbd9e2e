#include "fusion/fusion.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <utility>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define ORPOSE_FUSION_HAVE_AVX2 1
#endif

#include "Eigen/Geometry"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "core/status_macros.h"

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

// log2 to within kApproxLog2Error (a quadratic in the mantissa, no division),
// for a sample index that is then widened by a margin covering that error.
constexpr float kApproxLog2Error = 0.005f;
inline float ApproxLog2(float x) {
  uint32_t bits;
  std::memcpy(&bits, &x, sizeof(bits));
  const int exponent = static_cast<int>((bits >> 23) & 0xff) - 127;
  bits = (bits & 0x007fffffu) | 0x3f800000u;  // mantissa in [1, 2)
  float mantissa;
  std::memcpy(&mantissa, &bits, sizeof(mantissa));
  return exponent + (-0.34484843f * mantissa + 2.02466578f) * mantissa -
         1.67487759f;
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
  ORPOSE_RETURN_IF_ERROR(
      node.GetEnum("type", {"none", "orn_same_view", "orn_cross_view"}, &type));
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
                if (projected)
                  value =
                      original.SampleImage(v, term.source_joint, *projected);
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

// Projection of camera-frame points into one target heatmap, in float, and the
// directions of the half-planes that bound a heatmap rectangle's region in
// undistorted normalised coordinates.
struct TargetView {
  std::array<float, 6> heatmap_from_distorted;  // heatmap = G (x', y', 1)
  Distortion distortion = Distortion::kNone;
  float k1 = 0, k2 = 0, k3 = 0, p1 = 0, p2 = 0;
  double valid_radius = kInfinity;
  float valid_radius2 = std::numeric_limits<float>::infinity();
  int width = 0, height = 0;
  // distorted normalised = D (heatmap − g).
  Eigen::Matrix2d distorted_from_heatmap = Eigen::Matrix2d::Identity();
  Eigen::Vector2d heatmap_offset = Eigen::Vector2d::Zero();
  // Outward unit normals of the images of the heatmap's x = const and y = const
  // edges (order: y = y0, x = x1, y = y1, x = x0).
  std::array<Eigen::Vector2d, 4> normals;
  std::array<std::array<float, 2>, 4> normals_f;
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
  view.width = width;
  view.height = height;
  view.distortion = camera.distortion;
  view.k1 = static_cast<float>(camera.k1);
  view.k2 = static_cast<float>(camera.k2);
  view.k3 = static_cast<float>(camera.k3);
  view.p1 = static_cast<float>(camera.p1);
  view.p2 = static_cast<float>(camera.p2);
  view.valid_radius = LensValidRadius(camera);
  view.valid_radius2 =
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
  view.heatmap_from_distorted = {
      static_cast<float>(g(0, 0)), static_cast<float>(g(0, 1)),
      static_cast<float>(g(0, 2)), static_cast<float>(g(1, 0)),
      static_cast<float>(g(1, 1)), static_cast<float>(g(1, 2))};
  view.distorted_from_heatmap = g.leftCols<2>().inverse();
  view.heatmap_offset = g.col(2);
  // A rectangle of the heatmap is a parallelogram in distorted normalised
  // coordinates.
  const std::array<Eigen::Vector2d, 4> corners = {
      view.distorted_from_heatmap *
          (Eigen::Vector2d(0.0, 0.0) - view.heatmap_offset),
      view.distorted_from_heatmap *
          (Eigen::Vector2d(1.0, 0.0) - view.heatmap_offset),
      view.distorted_from_heatmap *
          (Eigen::Vector2d(1.0, 1.0) - view.heatmap_offset),
      view.distorted_from_heatmap *
          (Eigen::Vector2d(0.0, 1.0) - view.heatmap_offset)};
  const Eigen::Vector2d centroid =
      (corners[0] + corners[1] + corners[2] + corners[3]) / 4.0;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d edge = corners[(i + 1) % 4] - corners[i];
    Eigen::Vector2d normal(edge.y(), -edge.x());
    normal.normalize();
    if (normal.dot(0.5 * (corners[i] + corners[(i + 1) % 4]) - centroid) < 0.0)
      normal = -normal;
    view.normals[i] = normal;
    view.normals_f[i] = {static_cast<float>(normal.x()),
                         static_cast<float>(normal.y())};
  }
  return view;
}

// Offsets c of the four half-planes n_i·m ≤ c_i (m undistorted normalised) that
// contain every m whose projection falls in the heatmap rectangle (x0, x1) ×
// (y0, y1). Without distortion the region is the parallelogram itself (exact).
// With distortion the region is bounded by the undistorted rectangle boundary:
// the offsets go through the outermost of `samples_per_edge` undistorted
// boundary points per edge, plus a margin for the curvature between them; if
// the boundary leaves the lens model's valid radius, the valid disk bounds the
// region instead (every sample checks the radius).
std::array<float, 4> RegionOffsets(const Camera& camera, const TargetView& view,
                                   double x0, double y0, double x1, double y1,
                                   int samples_per_edge) {
  const std::array<Eigen::Vector2d, 4> corners = {
      view.distorted_from_heatmap *
          (Eigen::Vector2d(x0, y0) - view.heatmap_offset),
      view.distorted_from_heatmap *
          (Eigen::Vector2d(x1, y0) - view.heatmap_offset),
      view.distorted_from_heatmap *
          (Eigen::Vector2d(x1, y1) - view.heatmap_offset),
      view.distorted_from_heatmap *
          (Eigen::Vector2d(x0, y1) - view.heatmap_offset)};
  std::array<double, 4> offsets;
  offsets.fill(-kInfinity);
  if (camera.distortion == Distortion::kNone) {
    for (int i = 0; i < 4; ++i) {
      for (const Eigen::Vector2d& corner : corners) {
        offsets[i] = std::max(offsets[i], view.normals[i].dot(corner));
      }
    }
  } else {
    bool inside_valid_radius = true;
    double extent = 0.0;
    for (int e = 0; e < 4 && inside_valid_radius; ++e) {
      for (int s = 0; s < samples_per_edge; ++s) {
        const Eigen::Vector2d distorted =
            corners[e] + (corners[(e + 1) % 4] - corners[e]) *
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
        for (int i = 0; i < 4; ++i) {
          offsets[i] = std::max(offsets[i], view.normals[i].dot(undistorted));
        }
      }
    }
    for (int i = 0; i < 4; ++i) {
      offsets[i] = inside_valid_radius ? offsets[i] + 1e-3 * (extent + 1e-3)
                                       : view.valid_radius * 1.0001;
    }
  }
  return {static_cast<float>(offsets[0]), static_cast<float>(offsets[1]),
          static_cast<float>(offsets[2]), static_cast<float>(offsets[3])};
}

// Samples one ray's interval [k0, k1] and returns the maximum, including 0 when
// any sample of the K is outside the map or does not project.
template <Distortion kDistortion>
inline float SampleRay(const TargetView& view, const float* padded_map,
                       const float* depths, int k0, int k1, bool some_outside,
                       float ax, float ay, float az, float bx, float by,
                       float bz) {
  const std::array<float, 6>& g = view.heatmap_from_distorted;
  const float max_x = static_cast<float>(view.width),
              max_y = static_cast<float>(view.height);
  const int stride = view.width + 2;
  float best = some_outside ? 0.0f : -std::numeric_limits<float>::infinity();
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
      x = xd;
      y = yd;
    }
    const float hx = g[0] * x + g[1] * y + g[2];
    const float hy = g[3] * x + g[4] * y + g[5];
    if (!(hx > -1.0f && hx < max_x && hy > -1.0f && hy < max_y)) {
      best = std::max(best, 0.0f);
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

#ifdef ORPOSE_FUSION_HAVE_AVX2
// The same as SampleRay, eight depths at a time (AVX2 gathers for the bilinear
// corners). `depths` must be readable up to index k1 + 7.
template <Distortion kDistortion>
__attribute__((target("avx2"))) float SampleRayAvx2(
    const TargetView& view, const float* padded_map, const float* depths,
    int k0, int k1, bool some_outside, float ax, float ay, float az, float bx,
    float by, float bz) {
  const std::array<float, 6>& g = view.heatmap_from_distorted;
  const int stride = view.width + 2;
  const __m256 vax = _mm256_set1_ps(ax), vay = _mm256_set1_ps(ay),
               vaz = _mm256_set1_ps(az);
  const __m256 vbx = _mm256_set1_ps(bx), vby = _mm256_set1_ps(by),
               vbz = _mm256_set1_ps(bz);
  const __m256 min_depth =
      _mm256_set1_ps(static_cast<float>(Camera::kMinDepthMm));
  const __m256 one = _mm256_set1_ps(1.0f), minus_one = _mm256_set1_ps(-1.0f);
  const __m256 max_x = _mm256_set1_ps(static_cast<float>(view.width));
  const __m256 max_y = _mm256_set1_ps(static_cast<float>(view.height));
  const __m256 g0 = _mm256_set1_ps(g[0]), g1 = _mm256_set1_ps(g[1]),
               g2 = _mm256_set1_ps(g[2]);
  const __m256 g3 = _mm256_set1_ps(g[3]), g4 = _mm256_set1_ps(g[4]),
               g5 = _mm256_set1_ps(g[5]);
  const __m256 minus_infinity =
      _mm256_set1_ps(-std::numeric_limits<float>::infinity());
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  const __m256i vstride = _mm256_set1_epi32(stride);
  __m256 best = minus_infinity;
  for (int k = k0; k <= k1; k += 8) {
    const __m256 in_range = _mm256_castsi256_ps(_mm256_cmpgt_epi32(
        _mm256_set1_epi32(k1 - k + 1), lane));  // k + lane <= k1
    const __m256 d = _mm256_loadu_ps(depths + k);
    const __m256 mz = _mm256_add_ps(vaz, _mm256_mul_ps(d, vbz));
    __m256 ok = _mm256_cmp_ps(mz, min_depth, _CMP_GE_OQ);
    const __m256 inv_z = _mm256_div_ps(one, mz);
    __m256 x = _mm256_mul_ps(_mm256_add_ps(vax, _mm256_mul_ps(d, vbx)), inv_z);
    __m256 y = _mm256_mul_ps(_mm256_add_ps(vay, _mm256_mul_ps(d, vby)), inv_z);
    if constexpr (kDistortion != Distortion::kNone) {
      const __m256 r2 = _mm256_add_ps(_mm256_mul_ps(x, x), _mm256_mul_ps(y, y));
      ok = _mm256_and_ps(
          ok,
          _mm256_cmp_ps(r2, _mm256_set1_ps(view.valid_radius2), _CMP_LE_OQ));
      const __m256 radial = _mm256_add_ps(
          one,
          _mm256_mul_ps(
              r2,
              _mm256_add_ps(
                  _mm256_set1_ps(view.k1),
                  _mm256_mul_ps(
                      r2, _mm256_add_ps(
                              _mm256_set1_ps(view.k2),
                              _mm256_mul_ps(r2, _mm256_set1_ps(view.k3)))))));
      const __m256 p1 = _mm256_set1_ps(view.p1), p2 = _mm256_set1_ps(view.p2);
      const __m256 two = _mm256_set1_ps(2.0f);
      __m256 xd, yd;
      if constexpr (kDistortion == Distortion::kOpenCv) {
        const __m256 xy = _mm256_mul_ps(x, y);
        xd = _mm256_add_ps(
            _mm256_add_ps(_mm256_mul_ps(x, radial),
                          _mm256_mul_ps(_mm256_mul_ps(two, p1), xy)),
            _mm256_mul_ps(
                p2,
                _mm256_add_ps(r2, _mm256_mul_ps(two, _mm256_mul_ps(x, x)))));
        yd = _mm256_add_ps(
            _mm256_add_ps(
                _mm256_mul_ps(y, radial),
                _mm256_mul_ps(
                    p1, _mm256_add_ps(
                            r2, _mm256_mul_ps(two, _mm256_mul_ps(y, y))))),
            _mm256_mul_ps(_mm256_mul_ps(two, p2), xy));
      } else {
        const __m256 tangential =
            _mm256_add_ps(_mm256_mul_ps(p1, y), _mm256_mul_ps(p2, x));
        const __m256 factor = _mm256_add_ps(radial, tangential);
        xd = _mm256_add_ps(_mm256_mul_ps(x, factor), _mm256_mul_ps(p2, r2));
        yd = _mm256_add_ps(_mm256_mul_ps(y, factor), _mm256_mul_ps(p1, r2));
      }
      x = xd;
      y = yd;
    }
    const __m256 hx = _mm256_add_ps(
        _mm256_add_ps(_mm256_mul_ps(g0, x), _mm256_mul_ps(g1, y)), g2);
    const __m256 hy = _mm256_add_ps(
        _mm256_add_ps(_mm256_mul_ps(g3, x), _mm256_mul_ps(g4, y)), g5);
    ok = _mm256_and_ps(ok,
                       _mm256_and_ps(_mm256_cmp_ps(hx, minus_one, _CMP_GT_OQ),
                                     _mm256_cmp_ps(hx, max_x, _CMP_LT_OQ)));
    ok = _mm256_and_ps(ok,
                       _mm256_and_ps(_mm256_cmp_ps(hy, minus_one, _CMP_GT_OQ),
                                     _mm256_cmp_ps(hy, max_y, _CMP_LT_OQ)));
    // Padded coordinates (> 0 where ok, so truncation is floor); 0 elsewhere (a
    // safe index).
    const __m256 px = _mm256_and_ps(ok, _mm256_add_ps(hx, one));
    const __m256 py = _mm256_and_ps(ok, _mm256_add_ps(hy, one));
    const __m256i ix = _mm256_cvttps_epi32(px), iy = _mm256_cvttps_epi32(py);
    const __m256 wx = _mm256_sub_ps(px, _mm256_cvtepi32_ps(ix));
    const __m256 wy = _mm256_sub_ps(py, _mm256_cvtepi32_ps(iy));
    const __m256i index = _mm256_add_epi32(_mm256_mullo_epi32(iy, vstride), ix);
    const __m256 v00 = _mm256_i32gather_ps(padded_map, index, 4);
    const __m256 v01 = _mm256_i32gather_ps(padded_map + 1, index, 4);
    const __m256 v10 = _mm256_i32gather_ps(padded_map + stride, index, 4);
    const __m256 v11 = _mm256_i32gather_ps(padded_map + stride + 1, index, 4);
    const __m256 top =
        _mm256_add_ps(v00, _mm256_mul_ps(wx, _mm256_sub_ps(v01, v00)));
    const __m256 bottom =
        _mm256_add_ps(v10, _mm256_mul_ps(wx, _mm256_sub_ps(v11, v10)));
    __m256 value =
        _mm256_add_ps(top, _mm256_mul_ps(wy, _mm256_sub_ps(bottom, top)));
    value = _mm256_and_ps(ok, value);  // outside: 0
    value =
        _mm256_blendv_ps(minus_infinity, value, in_range);  // past k1: ignored
    best = _mm256_max_ps(best, value);
  }
  __m128 half =
      _mm_max_ps(_mm256_castps256_ps128(best), _mm256_extractf128_ps(best, 1));
  half = _mm_max_ps(half, _mm_movehl_ps(half, half));
  half = _mm_max_ss(half, _mm_shuffle_ps(half, half, 1));
  const float result = _mm_cvtss_f32(half);
  return some_outside ? std::max(result, 0.0f) : result;
}

// GCC 12's own AVX-512 intrinsics (_mm512_undefined_* inside the conversions)
// trip these.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// The same, sixteen depths at a time (AVX-512F). `depths` must be readable up
// to k1 + 15.
template <Distortion kDistortion>
__attribute__((target("avx512f"))) float SampleRayAvx512(
    const TargetView& view, const float* padded_map, const float* depths,
    int k0, int k1, bool some_outside, float ax, float ay, float az, float bx,
    float by, float bz) {
  const std::array<float, 6>& g = view.heatmap_from_distorted;
  const int stride = view.width + 2;
  const __m512 vax = _mm512_set1_ps(ax), vay = _mm512_set1_ps(ay),
               vaz = _mm512_set1_ps(az);
  const __m512 vbx = _mm512_set1_ps(bx), vby = _mm512_set1_ps(by),
               vbz = _mm512_set1_ps(bz);
  const __m512 min_depth =
      _mm512_set1_ps(static_cast<float>(Camera::kMinDepthMm));
  const __m512 one = _mm512_set1_ps(1.0f), minus_one = _mm512_set1_ps(-1.0f);
  const __m512 max_x = _mm512_set1_ps(static_cast<float>(view.width));
  const __m512 max_y = _mm512_set1_ps(static_cast<float>(view.height));
  const __m512 g0 = _mm512_set1_ps(g[0]), g1 = _mm512_set1_ps(g[1]),
               g2 = _mm512_set1_ps(g[2]);
  const __m512 g3 = _mm512_set1_ps(g[3]), g4 = _mm512_set1_ps(g[4]),
               g5 = _mm512_set1_ps(g[5]);
  const __m512i vstride = _mm512_set1_epi32(stride);
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20,
                                         22, 24, 26, 28, 30);
  const __m512i odd = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21,
                                        23, 25, 27, 29, 31);
  __m512 best = _mm512_set1_ps(-std::numeric_limits<float>::infinity());
  for (int k = k0; k <= k1; k += 16) {
    const int count = std::min(16, k1 - k + 1);
    const __mmask16 in_range = static_cast<__mmask16>((1u << count) - 1u);
    const __m512 d = _mm512_loadu_ps(depths + k);
    const __m512 mz = _mm512_add_ps(vaz, _mm512_mul_ps(d, vbz));
    __mmask16 ok = _mm512_cmp_ps_mask(mz, min_depth, _CMP_GE_OQ);
    const __m512 inv_z = _mm512_div_ps(one, mz);
    __m512 x = _mm512_mul_ps(_mm512_add_ps(vax, _mm512_mul_ps(d, vbx)), inv_z);
    __m512 y = _mm512_mul_ps(_mm512_add_ps(vay, _mm512_mul_ps(d, vby)), inv_z);
    if constexpr (kDistortion != Distortion::kNone) {
      const __m512 r2 = _mm512_add_ps(_mm512_mul_ps(x, x), _mm512_mul_ps(y, y));
      ok &= _mm512_cmp_ps_mask(r2, _mm512_set1_ps(view.valid_radius2),
                               _CMP_LE_OQ);
      const __m512 radial = _mm512_add_ps(
          one,
          _mm512_mul_ps(
              r2,
              _mm512_add_ps(
                  _mm512_set1_ps(view.k1),
                  _mm512_mul_ps(
                      r2, _mm512_add_ps(
                              _mm512_set1_ps(view.k2),
                              _mm512_mul_ps(r2, _mm512_set1_ps(view.k3)))))));
      const __m512 p1 = _mm512_set1_ps(view.p1), p2 = _mm512_set1_ps(view.p2);
      const __m512 two = _mm512_set1_ps(2.0f);
      __m512 xd, yd;
      if constexpr (kDistortion == Distortion::kOpenCv) {
        const __m512 xy = _mm512_mul_ps(x, y);
        xd = _mm512_add_ps(
            _mm512_add_ps(_mm512_mul_ps(x, radial),
                          _mm512_mul_ps(_mm512_mul_ps(two, p1), xy)),
            _mm512_mul_ps(
                p2,
                _mm512_add_ps(r2, _mm512_mul_ps(two, _mm512_mul_ps(x, x)))));
        yd = _mm512_add_ps(
            _mm512_add_ps(
                _mm512_mul_ps(y, radial),
                _mm512_mul_ps(
                    p1, _mm512_add_ps(
                            r2, _mm512_mul_ps(two, _mm512_mul_ps(y, y))))),
            _mm512_mul_ps(_mm512_mul_ps(two, p2), xy));
      } else {
        const __m512 tangential =
            _mm512_add_ps(_mm512_mul_ps(p1, y), _mm512_mul_ps(p2, x));
        const __m512 factor = _mm512_add_ps(radial, tangential);
        xd = _mm512_add_ps(_mm512_mul_ps(x, factor), _mm512_mul_ps(p2, r2));
        yd = _mm512_add_ps(_mm512_mul_ps(y, factor), _mm512_mul_ps(p1, r2));
      }
      x = xd;
      y = yd;
    }
    const __m512 hx = _mm512_add_ps(
        _mm512_add_ps(_mm512_mul_ps(g0, x), _mm512_mul_ps(g1, y)), g2);
    const __m512 hy = _mm512_add_ps(
        _mm512_add_ps(_mm512_mul_ps(g3, x), _mm512_mul_ps(g4, y)), g5);
    ok &= _mm512_cmp_ps_mask(hx, minus_one, _CMP_GT_OQ) &
          _mm512_cmp_ps_mask(hx, max_x, _CMP_LT_OQ) &
          _mm512_cmp_ps_mask(hy, minus_one, _CMP_GT_OQ) &
          _mm512_cmp_ps_mask(hy, max_y, _CMP_LT_OQ);
    ok &= in_range;
    const __m512 px = _mm512_maskz_add_ps(ok, hx, one);
    const __m512 py = _mm512_maskz_add_ps(ok, hy, one);
    const __m512i ix = _mm512_cvttps_epi32(px), iy = _mm512_cvttps_epi32(py);
    const __m512 wx = _mm512_sub_ps(px, _mm512_cvtepi32_ps(ix));
    const __m512 wy = _mm512_sub_ps(py, _mm512_cvtepi32_ps(iy));
    const __m512i index = _mm512_add_epi32(_mm512_mullo_epi32(iy, vstride), ix);
    // Each corner pair (left, right) is 8 contiguous bytes: gather it as one
    // double, then split the pairs into left and right corners with two
    // permutes.
    const __m256i index_lo = _mm512_castsi512_si256(index);
    const __m256i index_hi = _mm512_extracti64x4_epi64(index, 1);
    const __mmask8 ok_lo = static_cast<__mmask8>(ok);
    const __mmask8 ok_hi = static_cast<__mmask8>(ok >> 8);
    const __m512d zero_pd = _mm512_setzero_pd();
    const __m512 top_lo = _mm512_castpd_ps(
        _mm512_mask_i32gather_pd(zero_pd, ok_lo, index_lo, padded_map, 4));
    const __m512 top_hi = _mm512_castpd_ps(
        _mm512_mask_i32gather_pd(zero_pd, ok_hi, index_hi, padded_map, 4));
    const __m512 bottom_lo = _mm512_castpd_ps(_mm512_mask_i32gather_pd(
        zero_pd, ok_lo, index_lo, padded_map + stride, 4));
    const __m512 bottom_hi = _mm512_castpd_ps(_mm512_mask_i32gather_pd(
        zero_pd, ok_hi, index_hi, padded_map + stride, 4));
    const __m512 v00 = _mm512_permutex2var_ps(top_lo, even, top_hi);
    const __m512 v01 = _mm512_permutex2var_ps(top_lo, odd, top_hi);
    const __m512 v10 = _mm512_permutex2var_ps(bottom_lo, even, bottom_hi);
    const __m512 v11 = _mm512_permutex2var_ps(bottom_lo, odd, bottom_hi);
    const __m512 top =
        _mm512_add_ps(v00, _mm512_mul_ps(wx, _mm512_sub_ps(v01, v00)));
    const __m512 bottom =
        _mm512_add_ps(v10, _mm512_mul_ps(wx, _mm512_sub_ps(v11, v10)));
    const __m512 value = _mm512_maskz_add_ps(
        ok, top, _mm512_mul_ps(wy, _mm512_sub_ps(bottom, top)));
    // In range: the value (0 where not ok); past k1: ignored.
    best = _mm512_mask_max_ps(best, in_range, best, value);
  }
  const float result = _mm512_reduce_max_ps(best);
  return some_outside ? std::max(result, 0.0f) : result;
}
#pragma GCC diagnostic pop
#endif

using RayKernel = float (*)(const TargetView&, const float*, const float*, int,
                            int, bool, float, float, float, float, float,
                            float);

RayKernel SelectKernel(Distortion distortion, FusionOptions::Simd simd) {
#ifdef ORPOSE_FUSION_HAVE_AVX2
  using Simd = FusionOptions::Simd;
  static const bool has_avx512 = __builtin_cpu_supports("avx512f");
  if (has_avx512 && (simd == Simd::kAuto || simd == Simd::kAvx512)) {
    switch (distortion) {
      case Distortion::kNone:
        return &SampleRayAvx512<Distortion::kNone>;
      case Distortion::kOpenCv:
        return &SampleRayAvx512<Distortion::kOpenCv>;
      case Distortion::kH36m:
        return &SampleRayAvx512<Distortion::kH36m>;
    }
  }
  static const bool has_avx2 = __builtin_cpu_supports("avx2");
  if (has_avx2 && simd != Simd::kScalar) {
    switch (distortion) {
      case Distortion::kNone:
        return &SampleRayAvx2<Distortion::kNone>;
      case Distortion::kOpenCv:
        return &SampleRayAvx2<Distortion::kOpenCv>;
      case Distortion::kH36m:
        return &SampleRayAvx2<Distortion::kH36m>;
    }
  }
#endif
  switch (distortion) {
    case Distortion::kNone:
      return &SampleRay<Distortion::kNone>;
    case Distortion::kOpenCv:
      return &SampleRay<Distortion::kOpenCv>;
    case Distortion::kH36m:
      return &SampleRay<Distortion::kH36m>;
  }
  return &SampleRay<Distortion::kNone>;
}

// Without contraction into fused multiply-adds (which AVX-512 has), so that
// every variant of RaySpans performs the same IEEE float operations as the
// scalar one and gives the same spans (as the scalar code before them did).
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")

// The inputs of RaySpans for one ray: per (term, box) entry, as structure of
// arrays, a_z − 1 mm, c_i and β_i = c_i a_z − n_i·a_xy; per ray n_i·b_xy and
// b_z.
struct SpanInputs {
  const float* az1;
  std::array<const float*, 4> c, beta;
  std::array<float, 4> normal_dot_b;
  float bz, depth_min, depth_max, log2_depth_min, index_per_log2, index_error;
  float last_index;  // K − 1
};

// The sample span [k0, k1] of every entry of one ray (k0 > k1: no sample can
// be non-zero). Each constraint d·α ≤ β (α = n·b_xy − c b_z) lowers hi
// (α > 0) or raises lo (α < 0); α = 0 with β < 0 admits no depth. [lo, hi]
// becomes sample indices through the approximate log, widened by its error
// bound and rounded outwards.
void RaySpans(const SpanInputs& in, int num_entries, int* __restrict k0,
              int* __restrict k1) {
  const float bz = in.bz;
  const float* __restrict az1 = in.az1;
  const float* __restrict c0 = in.c[0];
  const float* __restrict c1 = in.c[1];
  const float* __restrict c2 = in.c[2];
  const float* __restrict c3 = in.c[3];
  const float* __restrict beta0 = in.beta[0];
  const float* __restrict beta1 = in.beta[1];
  const float* __restrict beta2 = in.beta[2];
  const float* __restrict beta3 = in.beta[3];
  const float nb0 = in.normal_dot_b[0], nb1 = in.normal_dot_b[1],
              nb2 = in.normal_dot_b[2], nb3 = in.normal_dot_b[3];
  for (int n = 0; n < num_entries; ++n) {
    float l = in.depth_min, h = in.depth_max;
    bool none = false;
    const auto apply = [&](float alpha, float beta) {
      const float ratio = beta / alpha;
      h = alpha > 0.0f ? (ratio < h ? ratio : h) : h;
      l = alpha < 0.0f ? (l < ratio ? ratio : l) : l;
      none = none | ((alpha == 0.0f) & (beta < 0.0f));
    };
    apply(-bz, az1[n]);
    apply(nb0 - c0[n] * bz, beta0[n]);
    apply(nb1 - c1[n] * bz, beta1[n]);
    apply(nb2 - c2[n] * bz, beta2[n]);
    apply(nb3 - c3[n] * bz, beta3[n]);
    const float first =
        std::floor((ApproxLog2(l) - in.log2_depth_min) * in.index_per_log2 -
                   in.index_error);
    const float last =
        std::ceil((ApproxLog2(h) - in.log2_depth_min) * in.index_per_log2 +
                  in.index_error);
    // Clamped in float: exact, the bounds are integers below 2^24.
    const float first_clamped = first > 0.0f ? first : 0.0f;
    const float last_clamped = last < in.last_index ? last : in.last_index;
    const bool empty = none | !(l <= h);
    k0[n] = empty ? 1 : static_cast<int>(first_clamped);
    k1[n] = empty ? 0 : static_cast<int>(last_clamped);
  }
}

#ifdef ORPOSE_FUSION_HAVE_AVX2
// ApproxLog2, lane by lane.
__attribute__((target("avx2"), always_inline)) inline __m256 ApproxLog2Avx2(
    __m256 x) {
  const __m256i bits = _mm256_castps_si256(x);
  const __m256i exponent = _mm256_sub_epi32(
      _mm256_and_si256(_mm256_srli_epi32(bits, 23), _mm256_set1_epi32(0xff)),
      _mm256_set1_epi32(127));
  const __m256 mantissa = _mm256_castsi256_ps(
      _mm256_or_si256(_mm256_and_si256(bits, _mm256_set1_epi32(0x007fffff)),
                      _mm256_set1_epi32(0x3f800000)));
  const __m256 quadratic = _mm256_sub_ps(
      _mm256_mul_ps(
          _mm256_add_ps(_mm256_mul_ps(_mm256_set1_ps(-0.34484843f), mantissa),
                        _mm256_set1_ps(2.02466578f)),
          mantissa),
      _mm256_set1_ps(1.67487759f));
  return _mm256_add_ps(_mm256_cvtepi32_ps(exponent), quadratic);
}

// The same, eight entries at a time with AVX2 intrinsics, operation for
// operation.
__attribute__((target("avx2"))) void RaySpansAvx2(const SpanInputs& in,
                                                  int num_entries, int* k0,
                                                  int* k1) {
  const __m256 zero = _mm256_setzero_ps();
  const __m256 bz = _mm256_set1_ps(in.bz), minus_bz = _mm256_set1_ps(-in.bz);
  const __m256 normal_dot_b[4] = {
      _mm256_set1_ps(in.normal_dot_b[0]), _mm256_set1_ps(in.normal_dot_b[1]),
      _mm256_set1_ps(in.normal_dot_b[2]), _mm256_set1_ps(in.normal_dot_b[3])};
  const __m256 log2_depth_min = _mm256_set1_ps(in.log2_depth_min);
  const __m256 index_per_log2 = _mm256_set1_ps(in.index_per_log2);
  const __m256 index_error = _mm256_set1_ps(in.index_error);
  const __m256 last_index = _mm256_set1_ps(in.last_index);
  const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  for (int n = 0; n < num_entries; n += 8) {
    const __m256i lanes =
        _mm256_cmpgt_epi32(_mm256_set1_epi32(num_entries - n), lane);
    __m256 l = _mm256_set1_ps(in.depth_min), h = _mm256_set1_ps(in.depth_max);
    __m256 none = zero;
    const auto apply = [&](__m256 alpha, __m256 beta)
        __attribute__((target("avx2"))) {
      const __m256 ratio = _mm256_div_ps(beta, alpha);
      h = _mm256_blendv_ps(h, ratio,
                           _mm256_and_ps(_mm256_cmp_ps(alpha, zero, _CMP_GT_OQ),
                                         _mm256_cmp_ps(ratio, h, _CMP_LT_OQ)));
      l = _mm256_blendv_ps(l, ratio,
                           _mm256_and_ps(_mm256_cmp_ps(alpha, zero, _CMP_LT_OQ),
                                         _mm256_cmp_ps(l, ratio, _CMP_LT_OQ)));
      none = _mm256_or_ps(none,
                          _mm256_and_ps(_mm256_cmp_ps(alpha, zero, _CMP_EQ_OQ),
                                        _mm256_cmp_ps(beta, zero, _CMP_LT_OQ)));
    };
    apply(minus_bz, _mm256_maskload_ps(in.az1 + n, lanes));
    for (int i = 0; i < 4; ++i) {
      apply(_mm256_sub_ps(
                normal_dot_b[i],
                _mm256_mul_ps(_mm256_maskload_ps(in.c[i] + n, lanes), bz)),
            _mm256_maskload_ps(in.beta[i] + n, lanes));
    }
    const __m256 first = _mm256_round_ps(
        _mm256_sub_ps(
            _mm256_mul_ps(_mm256_sub_ps(ApproxLog2Avx2(l), log2_depth_min),
                          index_per_log2),
            index_error),
        _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    const __m256 last = _mm256_round_ps(
        _mm256_add_ps(
            _mm256_mul_ps(_mm256_sub_ps(ApproxLog2Avx2(h), log2_depth_min),
                          index_per_log2),
            index_error),
        _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);
    const __m256 first_clamped =
        _mm256_blendv_ps(zero, first, _mm256_cmp_ps(first, zero, _CMP_GT_OQ));
    const __m256 last_clamped = _mm256_blendv_ps(
        last_index, last, _mm256_cmp_ps(last, last_index, _CMP_LT_OQ));
    const __m256i empty = _mm256_castps_si256(
        _mm256_or_ps(none, _mm256_cmp_ps(l, h, _CMP_NLE_UQ)));
    const __m256i i0 = _mm256_blendv_epi8(_mm256_cvttps_epi32(first_clamped),
                                          _mm256_set1_epi32(1), empty);
    const __m256i i1 = _mm256_blendv_epi8(_mm256_cvttps_epi32(last_clamped),
                                          _mm256_setzero_si256(), empty);
    _mm256_maskstore_epi32(k0 + n, lanes, i0);
    _mm256_maskstore_epi32(k1 + n, lanes, i1);
  }
}

// GCC 12's AVX-512 intrinsics trip these (see SampleRayAvx512).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// ApproxLog2, lane by lane.
__attribute__((target("avx512f"), always_inline)) inline __m512
ApproxLog2Avx512(__m512 x) {
  const __m512i bits = _mm512_castps_si512(x);
  const __m512i exponent = _mm512_sub_epi32(
      _mm512_and_si512(_mm512_srli_epi32(bits, 23), _mm512_set1_epi32(0xff)),
      _mm512_set1_epi32(127));
  const __m512 mantissa = _mm512_castsi512_ps(
      _mm512_or_si512(_mm512_and_si512(bits, _mm512_set1_epi32(0x007fffff)),
                      _mm512_set1_epi32(0x3f800000)));
  const __m512 quadratic = _mm512_sub_ps(
      _mm512_mul_ps(
          _mm512_add_ps(_mm512_mul_ps(_mm512_set1_ps(-0.34484843f), mantissa),
                        _mm512_set1_ps(2.02466578f)),
          mantissa),
      _mm512_set1_ps(1.67487759f));
  return _mm512_add_ps(_mm512_cvtepi32_ps(exponent), quadratic);
}

// The same, sixteen entries at a time with AVX-512F intrinsics, operation for
// operation.
__attribute__((target("avx512f"))) void RaySpansAvx512(const SpanInputs& in,
                                                       int num_entries, int* k0,
                                                       int* k1) {
  const __m512 zero = _mm512_setzero_ps();
  const __m512 bz = _mm512_set1_ps(in.bz), minus_bz = _mm512_set1_ps(-in.bz);
  const __m512 normal_dot_b[4] = {
      _mm512_set1_ps(in.normal_dot_b[0]), _mm512_set1_ps(in.normal_dot_b[1]),
      _mm512_set1_ps(in.normal_dot_b[2]), _mm512_set1_ps(in.normal_dot_b[3])};
  const __m512 log2_depth_min = _mm512_set1_ps(in.log2_depth_min);
  const __m512 index_per_log2 = _mm512_set1_ps(in.index_per_log2);
  const __m512 index_error = _mm512_set1_ps(in.index_error);
  const __m512 last_index = _mm512_set1_ps(in.last_index);
  for (int n = 0; n < num_entries; n += 16) {
    const int count = std::min(16, num_entries - n);
    const __mmask16 lanes = static_cast<__mmask16>((1u << count) - 1u);
    __m512 l = _mm512_set1_ps(in.depth_min), h = _mm512_set1_ps(in.depth_max);
    __mmask16 none = 0;
    const auto apply = [&](__m512 alpha, __m512 beta) {
      const __m512 ratio = _mm512_div_ps(beta, alpha);
      h = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(alpha, zero, _CMP_GT_OQ) &
                                   _mm512_cmp_ps_mask(ratio, h, _CMP_LT_OQ),
                               h, ratio);
      l = _mm512_mask_blend_ps(_mm512_cmp_ps_mask(alpha, zero, _CMP_LT_OQ) &
                                   _mm512_cmp_ps_mask(l, ratio, _CMP_LT_OQ),
                               l, ratio);
      none |= _mm512_cmp_ps_mask(alpha, zero, _CMP_EQ_OQ) &
              _mm512_cmp_ps_mask(beta, zero, _CMP_LT_OQ);
    };
    apply(minus_bz, _mm512_maskz_loadu_ps(lanes, in.az1 + n));
    for (int i = 0; i < 4; ++i) {
      apply(_mm512_sub_ps(
                normal_dot_b[i],
                _mm512_mul_ps(_mm512_maskz_loadu_ps(lanes, in.c[i] + n), bz)),
            _mm512_maskz_loadu_ps(lanes, in.beta[i] + n));
    }
    const __m512 first = _mm512_roundscale_ps(
        _mm512_sub_ps(
            _mm512_mul_ps(_mm512_sub_ps(ApproxLog2Avx512(l), log2_depth_min),
                          index_per_log2),
            index_error),
        _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
    const __m512 last = _mm512_roundscale_ps(
        _mm512_add_ps(
            _mm512_mul_ps(_mm512_sub_ps(ApproxLog2Avx512(h), log2_depth_min),
                          index_per_log2),
            index_error),
        _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC);
    const __m512 first_clamped = _mm512_mask_blend_ps(
        _mm512_cmp_ps_mask(first, zero, _CMP_GT_OQ), zero, first);
    const __m512 last_clamped = _mm512_mask_blend_ps(
        _mm512_cmp_ps_mask(last, last_index, _CMP_LT_OQ), last_index, last);
    const __mmask16 empty =
        none | static_cast<__mmask16>(~_mm512_cmp_ps_mask(l, h, _CMP_LE_OQ));
    const __m512i i0 = _mm512_mask_blend_epi32(
        empty, _mm512_cvttps_epi32(first_clamped), _mm512_set1_epi32(1));
    const __m512i i1 = _mm512_mask_blend_epi32(
        empty, _mm512_cvttps_epi32(last_clamped), _mm512_setzero_si512());
    _mm512_mask_storeu_epi32(k0 + n, lanes, i0);
    _mm512_mask_storeu_epi32(k1 + n, lanes, i1);
  }
}
#pragma GCC diagnostic pop
#endif

#pragma GCC pop_options

using SpanFunction = void (*)(const SpanInputs&, int, int*, int*);

SpanFunction SelectSpanFunction(FusionOptions::Simd simd) {
#ifdef ORPOSE_FUSION_HAVE_AVX2
  using Simd = FusionOptions::Simd;
  static const bool has_avx512 = __builtin_cpu_supports("avx512f");
  if (has_avx512 && (simd == Simd::kAuto || simd == Simd::kAvx512))
    return &RaySpansAvx512;
  static const bool has_avx2 = __builtin_cpu_supports("avx2");
  if (has_avx2 && simd != Simd::kScalar) return &RaySpansAvx2;
#endif
  return &RaySpans;
}

// The rectangles (x0, x1) × (y0, y1), open, outside which the bilinear samples
// of a map are exactly 0: the bounding boxes of its 8-connected groups of
// non-zero pixels widened by one pixel, overlapping ones merged, at most
// `max_boxes` (the closest merged first).
struct Box {
  double x0, y0, x1, y1;
};
std::vector<Box> NonZeroBoxes(const float* map, int width, int height,
                              int max_boxes, std::vector<int>* labels,
                              std::vector<int>* stack) {
  std::vector<Box> boxes;
  labels->assign(static_cast<size_t>(width) * height, -1);
  for (int start = 0; start < width * height; ++start) {
    if (map[start] == 0.0f || (*labels)[start] >= 0) continue;
    const int label = static_cast<int>(boxes.size());
    Box box{1e9, 1e9, -1e9, -1e9};
    stack->clear();
    stack->push_back(start);
    (*labels)[start] = label;
    while (!stack->empty()) {
      const int p = stack->back();
      stack->pop_back();
      const int px = p % width, py = p / width;
      box.x0 = std::min<double>(box.x0, px);
      box.x1 = std::max<double>(box.x1, px);
      box.y0 = std::min<double>(box.y0, py);
      box.y1 = std::max<double>(box.y1, py);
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
    boxes.push_back({box.x0 - 1.0, box.y0 - 1.0, box.x1 + 1.0, box.y1 + 1.0});
  }
  auto merged = [](const Box& a, const Box& b) {
    return Box{std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1),
               std::max(a.y1, b.y1)};
  };
  auto area = [](const Box& a) { return (a.x1 - a.x0) * (a.y1 - a.y0); };
  bool changed = true;
  while (changed) {
    changed = false;
    for (size_t i = 0; i < boxes.size() && !changed; ++i) {
      for (size_t j = i + 1; j < boxes.size() && !changed; ++j) {
        const Box& a = boxes[i];
        const Box& b = boxes[j];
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
  return boxes;
}

}  // namespace

struct HeatmapFuser::Impl {
  std::vector<ViewGeometry> views;
  std::vector<float> padded;    // [V][J][(H+2)(W+2)], zero border
  std::vector<float> term_sum;  // [V][J][evaluation pixels]
  std::vector<float> depths;
  std::vector<float> full_sum;  // [V][J][H·W] when stride > 1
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

  // Depth table and the evaluation grid.
  // The depth table, padded with 16 copies of the last depth for the 16-wide
  // kernel.
  if (static_cast<int>(s.depths.size()) != K + 16 ||
      s.depths.front() != static_cast<float>(options_.depth_min_mm) ||
      s.depths.back() != static_cast<float>(options_.depth_max_mm)) {
    const std::vector<double> depths = LogUniformDepths(options_);
    s.depths.assign(depths.begin(), depths.end());
    s.depths.resize(K + 16, s.depths.back());
  }
  const float log2_depth_min =
      std::log2(static_cast<float>(options_.depth_min_mm));
  const float index_per_log2 = static_cast<float>(
      (K - 1) / std::log2(options_.depth_max_mm / options_.depth_min_mm));
  // The index error of the approximate log (plus float rounding): each interval
  // is widened by it on both sides before rounding outwards.
  const float index_error = kApproxLog2Error * index_per_log2 + 1e-2f;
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
  // outside the boxes of NonZeroBoxes. The clipping uses those boxes instead of
  // the whole map, which skips exactly-zero samples and changes nothing else.
  constexpr int kMaxBoxes = 4;
  struct MapRegion {
    std::vector<std::array<float, 4>>
        box_offsets;  // per box, the half-plane offsets c_i
  };
  std::vector<MapRegion> regions(static_cast<size_t>(num_views) * num_joints);
  std::vector<int> labels, stack;
  for (int v = 0; v < num_views; ++v) {
    for (int j = 0; j < num_joints; ++j) {
      if (!is_source[j]) continue;
      MapRegion& region = regions[static_cast<size_t>(v) * num_joints + j];
      for (const Box& box : NonZeroBoxes(heatmaps->map(v, j), width, height,
                                         kMaxBoxes, &labels, &stack)) {
        const bool large =
            box.x1 - box.x0 > 0.5 * width || box.y1 - box.y0 > 0.5 * height;
        region.box_offsets.push_back(
            RegionOffsets(cameras[v], s.views[v].target, box.x0, box.y0, box.x1,
                          box.y1, large ? 64 : 12));
      }
    }
  }

  const bool cross_view = options_.type == FusionOptions::Type::kOrnCrossView;
  const int num_terms = static_cast<int>(terms.size());
  std::vector<std::array<float, 3>> term_a(num_terms);
  // Per (term, box) entry, as structure of arrays: a_z − 1 mm, and per
  // half-plane c_i and β_i = c_i a_z − n_i·a_xy. A term's entries are
  // consecutive: [entry_begin[t], entry_begin[t+1]).
  const int max_entries = num_terms * kMaxBoxes;
  std::vector<float> soa_az1(max_entries);
  std::vector<int> span_k0(max_entries), span_k1(max_entries);
  std::array<std::vector<float>, 4> soa_c, soa_beta;
  for (int i = 0; i < 4; ++i) {
    soa_c[i].resize(max_entries);
    soa_beta[i].resize(max_entries);
  }
  std::vector<int> entry_begin(num_terms + 1);
  const float depth_min = static_cast<float>(options_.depth_min_mm);
  const float depth_max = static_cast<float>(options_.depth_max_mm);
  std::vector<float*> term_out(num_terms);
  for (int u = 0; u < num_views; ++u) {
    const Camera& source = cameras[u];
    const ViewGeometry& source_view = s.views[u];
    const int num_targets = cross_view ? num_views : 1;
    const float target_weight = 1.0f / num_targets;
    for (int t = 0; t < num_terms; ++t) {
      term_out[t] = s.term_sum.data() + (static_cast<size_t>(u) * num_joints +
                                         terms[t].target_joint) *
                                            eval_pixels;
    }
    for (int v = 0; v < num_views; ++v) {
      if (!cross_view && v != u) continue;
      const Camera& target = cameras[v];
      const TargetView& view = s.views[v].target;
      const RayKernel kernel = SelectKernel(view.distortion, options_.simd);
      const SpanFunction span_function = SelectSpanFunction(options_.simd);
      const Eigen::Matrix3f target_from_source =
          (target.cam_from_world * source.cam_from_world.transpose())
              .cast<float>();
      int num_entries = 0;
      for (int t = 0; t < num_terms; ++t) {
        const Eigen::Vector3d a = target.cam_from_world *
                                  (source.center_in_world -
                                   target.center_in_world + terms[t].offset_mm);
        term_a[t] = {static_cast<float>(a.x()), static_cast<float>(a.y()),
                     static_cast<float>(a.z())};
        entry_begin[t] = num_entries;
        const MapRegion& region = regions[static_cast<size_t>(v) * num_joints +
                                          terms[t].source_joint];
        for (const std::array<float, 4>& offsets : region.box_offsets) {
          soa_az1[num_entries] =
              static_cast<float>(a.z() - Camera::kMinDepthMm);
          for (int i = 0; i < 4; ++i) {
            const Eigen::Vector2d& n = view.normals[i];
            soa_c[i][num_entries] = offsets[i];
            soa_beta[i][num_entries] = static_cast<float>(
                offsets[i] * a.z() - n.x() * a.x() - n.y() * a.y());
          }
          ++num_entries;
        }
      }
      entry_begin[num_terms] = num_entries;
      if (num_entries == 0)
        continue;  // every source map all zero: every term gains 0
      SpanInputs span_inputs;
      span_inputs.az1 = soa_az1.data();
      for (int i = 0; i < 4; ++i) {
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
        std::array<float, 4> normal_dot_b;
        for (int i = 0; i < 4; ++i) {
          normal_dot_b[i] =
              view.normals_f[i][0] * b.x() + view.normals_f[i][1] * b.y();
        }
        span_inputs.normal_dot_b = normal_dot_b;
        span_inputs.bz = b.z();
        span_function(span_inputs, num_entries, span_k0.data(), span_k1.data());
        for (int t = 0; t < num_terms; ++t) {
          const std::array<float, 3>& a = term_a[t];
          // The samples of every box's interval; the others are exactly 0, and
          // 0 enters the maximum unless the intervals cover all K samples.
          float best = -std::numeric_limits<float>::infinity();
          std::array<std::pair<int, int>, kMaxBoxes> spans;
          int num_spans = 0;
          for (int n = entry_begin[t]; n < entry_begin[t + 1]; ++n) {
            const int k0 = span_k0[n], k1 = span_k1[n];
            if (k0 > k1) continue;
            const float* padded =
                s.padded.data() +
                (static_cast<size_t>(v) * num_joints + terms[t].source_joint) *
                    padded_size;
            best = std::max(
                best, kernel(view, padded, s.depths.data(), k0, k1, false, a[0],
                             a[1], a[2], b.x(), b.y(), b.z()));
            spans[num_spans++] = {k0, k1};
          }
          if (num_spans == 0) continue;  // every sample 0: the sum gains 0
          // Do the spans cover 0 .. K − 1?
          for (int i = 1; i < num_spans;
               ++i) {  // insertion sort by first sample
            for (int j = i; j > 0 && spans[j].first < spans[j - 1].first; --j) {
              std::swap(spans[j], spans[j - 1]);
            }
          }
          int covered = 0;  // samples 0 .. covered − 1 are covered
          for (int i = 0; i < num_spans && spans[i].first <= covered; ++i) {
            covered = std::max(covered, spans[i].second + 1);
          }
          if (covered < K) best = std::max(best, 0.0f);
          term_out[t][e] += target_weight * best;
        }
      }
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
