#include "solvers/psm_grid.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <limits>
#include <memory>
#include <tuple>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace orpose::psm {
namespace {

constexpr float kNegInf = -std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr int kWidth = 16;          // x-extent of one kernel accumulator (floats)
constexpr int kRows = 4;            // y-rows sharing one pass over the stencil
constexpr int kSlack = 2 * kWidth;  // the kernel reads whole accumulators past a row's end

// The padded copy of a volume: n³ values inside, `pad` bins of `fill` around each face and
// kSlack values of `fill` at the end. Reset() keeps the buffer (and its border) when the
// shape and fill do not change.
class PaddedVolume {
 public:
  void Reset(int n, int pad, float fill) {
    if (n == n_ && pad == pad_ && (fill == fill_ || (std::isnan(fill) && std::isnan(fill_)))) {
      return;
    }
    n_ = n;
    pad_ = pad;
    np_ = n + 2 * pad;
    fill_ = fill;
    const size_t size = static_cast<size_t>(np_) * np_ * np_ + kSlack;
    data_.assign(size, fill);
  }
  void Fill(const float* volume) {
    for (int z = 0; z < n_; ++z) {
      for (int y = 0; y < n_; ++y) {
        std::copy_n(volume + (static_cast<size_t>(z) * n_ + y) * n_, n_,
                    data_.data() + Index(0, y, z));
      }
    }
  }
  size_t Index(int x, int y, int z) const {
    return (static_cast<size_t>(z + pad_) * np_ + (y + pad_)) * np_ + (x + pad_);
  }
  int64_t LinearOffset(const Eigen::Vector3i& d) const {
    return (static_cast<int64_t>(d.z()) * np_ + d.y()) * np_ + d.x();
  }
  int row_stride() const { return np_; }
  size_t level_size() const { return static_cast<size_t>(np_) * np_ * np_ + kSlack; }
  const float* data() const { return data_.data(); }

  // Running maxima along the memory order: level k (stored k·level_size() after level 0)
  // holds max(level0[i .. i + 2^k − 1]). Windows that cross a row are never queried.
  void BuildMaxLevels(int levels) {
    const size_t size = level_size();
    if (data_.size() < levels * size) data_.resize(levels * size);
    for (int k = 1; k < levels; ++k) {
      const float* below = data_.data() + (k - 1) * size;
      float* level = data_.data() + k * size;
      const size_t half = size_t{1} << (k - 1);
      for (size_t i = 0; i + half < size; ++i) level[i] = std::max(below[i], below[i + half]);
      for (size_t i = size - half; i < size; ++i) level[i] = below[i];
    }
  }

 private:
  int n_ = -1, pad_ = -1, np_ = 0;
  float fill_ = 0.0f;
  std::vector<float> data_;
};

// GCC/Clang vector of kWidth floats; lowered to the widest registers of each target clone.
typedef float FloatBlock __attribute__((vector_size(kWidth * sizeof(float))));

// out[p] = max_k (src[p + offset_k] ⊕ value_k) over the n³ bins p, with ⊕ = + or ×. NaN
// terms (the padding of the product domain) never win: `v > acc` is false for NaN. Blocks
// of kRows rows × kWidth bins keep their maxima in registers over the whole stencil.
template <bool kMultiply, int kBlockRows>
inline __attribute__((always_inline)) void StencilBlock(const float* chunk, int stride,
                                                        const int64_t* offsets, const float* values,
                                                        int count, FloatBlock* acc) {
  for (int r = 0; r < kBlockRows; ++r) {
    for (int i = 0; i < kWidth; ++i) acc[r][i] = kNegInf;
  }
  for (int k = 0; k < count; ++k) {
    const float* s = chunk + offsets[k];
    const float w = values[k];
    for (int r = 0; r < kBlockRows; ++r) {
      FloatBlock v;
      __builtin_memcpy(&v, s + static_cast<int64_t>(r) * stride, sizeof(v));
      v = kMultiply ? v * w : v + w;
      acc[r] = v > acc[r] ? v : acc[r];
    }
  }
}

template <bool kMultiply>
inline __attribute__((always_inline)) void StencilMaxBody(const PaddedVolume& src, int n,
                                                          const int64_t* offsets,
                                                          const float* values, int count,
                                                          float* out) {
  const int stride = src.row_stride();
  FloatBlock acc[kRows];
  for (int z = 0; z < n; ++z) {
    int y = 0;
    for (; y + kRows <= n; y += kRows) {
      for (int x0 = 0; x0 < n; x0 += kWidth) {
        StencilBlock<kMultiply, kRows>(src.data() + src.Index(x0, y, z), stride, offsets, values,
                                       count, acc);
        const int lanes = std::min(kWidth, n - x0);
        for (int r = 0; r < kRows; ++r) {
          float* o = out + (static_cast<size_t>(z) * n + y + r) * n + x0;
          for (int i = 0; i < lanes; ++i) o[i] = acc[r][i];
        }
      }
    }
    for (; y < n; ++y) {
      for (int x0 = 0; x0 < n; x0 += kWidth) {
        StencilBlock<kMultiply, 1>(src.data() + src.Index(x0, y, z), stride, offsets, values, count,
                                   acc);
        const int lanes = std::min(kWidth, n - x0);
        float* o = out + (static_cast<size_t>(z) * n + y) * n + x0;
        for (int i = 0; i < lanes; ++i) o[i] = acc[0][i];
      }
    }
  }
}

__attribute__((target_clones("avx512f", "avx2", "default"))) void StencilMaxAdd(
    const PaddedVolume& src, int n, const int64_t* offsets, const float* values, int count,
    float* out) {
  StencilMaxBody<false>(src, n, offsets, values, count, out);
}

__attribute__((target_clones("avx512f", "avx2", "default"))) void StencilMaxMultiply(
    const PaddedVolume& src, int n, const int64_t* offsets, const float* values, int count,
    float* out) {
  StencilMaxBody<true>(src, n, offsets, values, count, out);
}

// Every offset has the same value (e.g. a limb without an orientation term).
bool Uniform(const Stencil& stencil) {
  if (stencil.values.empty()) return false;
  for (float v : stencil.values) {
    if (v != stencil.values.front()) return false;
  }
  return true;
}

bool InGrid(const Eigen::Vector3i& p, int n) {
  return p.x() >= 0 && p.y() >= 0 && p.z() >= 0 && p.x() < n && p.y() < n && p.z() < n;
}

Eigen::Vector3i BinOf(int index, int n) {
  return Eigen::Vector3i(index % n, (index / n) % n, index / (n * n));
}

int IndexOf(const Eigen::Vector3i& p, int n) { return (p.z() * n + p.y()) * n + p.x(); }

}  // namespace

struct GridWorkspace {
  PaddedVolume padded;
  std::vector<int64_t> linear_offsets;
  std::vector<std::vector<float>> energy, message, outside;
  std::vector<float> rest;
  std::vector<Eigen::Vector3i> signed_offsets;
  std::vector<int64_t> run_offsets;  // of the running-max levels, for a uniform stencil
  int levels = 1;
  std::vector<float> uniform_values;
};

std::shared_ptr<GridWorkspace> NewGridWorkspace() { return std::make_shared<GridWorkspace>(); }

namespace {

// The grid DP over a workspace's buffers.
class GridTreeSolver {
 public:
  GridTreeSolver(int n, const std::vector<int>& parents, const std::vector<Stencil>& stencils,
                 Domain domain, GridWorkspace* workspace)
      : n_(n),
        n3_(n * n * n),
        parents_(parents),
        stencils_(stencils),
        domain_(domain),
        padded_(workspace->padded),
        linear_offsets_(workspace->linear_offsets),
        ws_(*workspace) {
    pad_ = 0;
    for (size_t j = 1; j < stencils.size(); ++j) pad_ = std::max(pad_, stencils[j].Radius());
    children_.resize(parents.size());
    for (size_t j = 1; j < parents.size(); ++j) children_[parents[j]].push_back(j);
  }

  absl::StatusOr<TreeResult> Solve(const std::vector<std::vector<float>>& unary,
                                   bool with_confidence);

 private:
  bool multiply() const { return domain_ == Domain::kSignedProduct; }
  float Identity() const { return multiply() ? 1.0f : 0.0f; }
  void Accumulate(const float* message, float* energy) const {
    if (multiply()) {
      for (int i = 0; i < n3_; ++i) energy[i] *= message[i];
    } else {
      for (int i = 0; i < n3_; ++i) energy[i] += message[i];
    }
  }
  // message[p] = max over d in the stencil of src[p + sign·d] ⊕ value(d); in the product
  // domain also max with 0 when some in-grid state lies outside the stencil.
  void Message(const float* src, const Stencil& stencil, int sign, float* message);
  bool SomeStateUncovered(const Stencil& stencil, int sign, int state) const;
  // Builds the run lookups of a uniform stencil into the workspace; false when they would
  // not pay off.
  bool UniformRunLookups(const Stencil& stencil, int sign);

  const int n_, n3_;
  const std::vector<int>& parents_;
  const std::vector<Stencil>& stencils_;
  const Domain domain_;
  int pad_ = 0;
  std::vector<std::vector<int>> children_;
  PaddedVolume& padded_;
  std::vector<int64_t>& linear_offsets_;
  GridWorkspace& ws_;
};

bool GridTreeSolver::SomeStateUncovered(const Stencil& stencil, int sign, int state) const {
  if (static_cast<int64_t>(stencil.offsets.size()) < n3_) return true;
  const Eigen::Vector3i p = BinOf(state, n_);
  int64_t covered = 0;
  for (const Eigen::Vector3i& d : stencil.offsets) covered += InGrid(p + sign * d, n_);
  return covered < n3_;
}

void GridTreeSolver::Message(const float* src, const Stencil& stencil, int sign, float* message) {
  padded_.Reset(n_, pad_, multiply() ? kNaN : kNegInf);
  padded_.Fill(src);
  linear_offsets_.resize(stencil.offsets.size());
  for (size_t k = 0; k < stencil.offsets.size(); ++k) {
    linear_offsets_[k] = padded_.LinearOffset(sign * stencil.offsets[k]);
  }
  const int count = static_cast<int>(stencil.offsets.size());
  if (multiply()) {
    StencilMaxMultiply(padded_, n_, linear_offsets_.data(), stencil.values.data(), count, message);
    for (int i = 0; i < n3_; ++i) {
      if (message[i] < 0.0f || std::isinf(message[i])) {
        if (SomeStateUncovered(stencil, sign, i)) message[i] = std::max(message[i], 0.0f);
      }
    }
  } else if (!Uniform(stencil) || !UniformRunLookups(stencil, sign)) {
    StencilMaxAdd(padded_, n_, linear_offsets_.data(), stencil.values.data(), count, message);
  } else {
    // One value for every offset: the max over each x-run of the stencil is read from the
    // running-max levels, two lookups per run (a sparse table), then the value is added.
    padded_.BuildMaxLevels(ws_.levels);
    ws_.uniform_values.assign(ws_.run_offsets.size(), stencil.values.front());
    StencilMaxAdd(padded_, n_, ws_.run_offsets.data(), ws_.uniform_values.data(),
                  static_cast<int>(ws_.run_offsets.size()), message);
  }
}

bool GridTreeSolver::UniformRunLookups(const Stencil& stencil, int sign) {
  std::vector<Eigen::Vector3i>& signed_offsets = ws_.signed_offsets;
  signed_offsets.clear();
  for (const Eigen::Vector3i& d : stencil.offsets) signed_offsets.push_back(sign * d);
  std::sort(signed_offsets.begin(), signed_offsets.end(),
            [](const Eigen::Vector3i& a, const Eigen::Vector3i& b) {
              return std::make_tuple(a.z(), a.y(), a.x()) < std::make_tuple(b.z(), b.y(), b.x());
            });
  ws_.run_offsets.clear();
  ws_.levels = 1;
  for (size_t begin = 0; begin < signed_offsets.size();) {
    size_t end = begin + 1;
    while (end < signed_offsets.size() && signed_offsets[end].z() == signed_offsets[begin].z() &&
           signed_offsets[end].y() == signed_offsets[begin].y() &&
           signed_offsets[end].x() == signed_offsets[end - 1].x() + 1) {
      ++end;
    }
    const int width = static_cast<int>(end - begin);
    int k = 0;
    while ((2 << k) <= width) ++k;
    ws_.levels = std::max(ws_.levels, k + 1);
    const int64_t base = static_cast<int64_t>(k) * padded_.level_size();
    const Eigen::Vector3i first = signed_offsets[begin];
    const Eigen::Vector3i last_window = first + Eigen::Vector3i(width - (1 << k), 0, 0);
    ws_.run_offsets.push_back(base + padded_.LinearOffset(first));
    if (last_window != first) ws_.run_offsets.push_back(base + padded_.LinearOffset(last_window));
    begin = end;
  }
  // Worth it when the lookups are clearly fewer than the offsets (the levels cost a pass
  // over the padded volume each).
  return 2 * ws_.run_offsets.size() < stencil.offsets.size();
}

absl::StatusOr<TreeResult> GridTreeSolver::Solve(const std::vector<std::vector<float>>& unary,
                                                 bool with_confidence) {
  const int num_joints = static_cast<int>(parents_.size());
  const std::vector<int> order = TopologicalOrder(parents_);
  if (order.empty()) return absl::InvalidArgumentError("psm: the joints do not form a tree");

  // Upward pass: energy[j] = unary[j] ⊗ (⊗ over children c of message[c]).
  std::vector<std::vector<float>>& energy = ws_.energy;
  std::vector<std::vector<float>>& message = ws_.message;
  energy.resize(num_joints);
  message.resize(num_joints);
  for (int i = num_joints - 1; i >= 0; --i) {
    const int j = order[i];
    energy[j] = unary[j];
    for (int c : children_[j]) Accumulate(message[c].data(), energy[j].data());
    if (j != 0) {
      message[j].resize(n3_);
      // message[j][p] = max_d energy_j[p + d] ⊕ ψ(d), indexed by the parent's state p.
      Message(energy[j].data(), stencils_[j], +1, message[j].data());
    }
  }

  TreeResult result;
  result.states.assign(num_joints, 0);
  const std::vector<float>& root_energy = energy[0];
  int best = 0;
  for (int i = 1; i < n3_; ++i) {
    if (root_energy[i] > root_energy[best]) best = i;
  }
  const float best_score = root_energy[best];
  const bool feasible = multiply() ? best_score > 0.0f : best_score > kNegInf;
  if (!feasible) {
    return absl::NotFoundError(
        "psm: no pose on the grid has nonzero heatmap evidence at every joint while meeting "
        "the limb constraints");
  }
  result.states[0] = best;
  result.score = best_score;

  // Backtracking, parents first; ties go to the lowest child index.
  for (int i = 1; i < num_joints; ++i) {
    const int c = order[i];
    const Eigen::Vector3i p = BinOf(result.states[parents_[c]], n_);
    const Stencil& stencil = stencils_[c];
    const std::vector<float>& e = energy[c];
    if (!multiply()) {
      float best_value = kNegInf;
      int best_state = -1;
      for (size_t k = 0; k < stencil.offsets.size(); ++k) {
        const Eigen::Vector3i q = p + stencil.offsets[k];
        if (!InGrid(q, n_)) continue;
        const float v = e[IndexOf(q, n_)] + stencil.values[k];
        if (v > best_value || best_state < 0) {
          best_value = v;
          best_state = IndexOf(q, n_);
        }
      }
      result.states[c] = best_state;
    } else {
      // Every child state, as the reference's dense masked matrix: ψ = 0 off the stencil.
      const int r = stencil.Radius();
      const int side = 2 * r + 1;
      std::vector<float> table(static_cast<size_t>(side) * side * side, 0.0f);
      for (size_t k = 0; k < stencil.offsets.size(); ++k) {
        const Eigen::Vector3i d = stencil.offsets[k] + Eigen::Vector3i::Constant(r);
        table[(d.z() * side + d.y()) * side + d.x()] = stencil.values[k];
      }
      float best_value = kNegInf;
      int best_state = 0;
      for (int q = 0; q < n3_; ++q) {
        const Eigen::Vector3i d = BinOf(q, n_) - p;
        float psi = 0.0f;
        if (d.cwiseAbs().maxCoeff() <= r) {
          const Eigen::Vector3i t = d + Eigen::Vector3i::Constant(r);
          psi = table[(t.z() * side + t.y()) * side + t.x()];
        }
        const float v = psi * e[q];
        if (v > best_value) {
          best_value = v;
          best_state = q;
        }
      }
      result.states[c] = best_state;
    }
  }
  if (!with_confidence) return result;

  // Downward pass: outside[c][q] = max_{parent state p} ψ(q − p) ⊕ rest_parent(p), with
  // rest_parent = unary ⊗ outside ⊗ the messages of the parent's other children.
  std::vector<std::vector<float>>& outside = ws_.outside;
  outside.resize(num_joints);
  outside[0].assign(n3_, Identity());
  std::vector<float>& rest = ws_.rest;
  for (int i = 0; i < num_joints; ++i) {
    const int j = order[i];
    for (int c : children_[j]) {
      rest = unary[j];
      Accumulate(outside[j].data(), rest.data());
      for (int other : children_[j]) {
        if (other != c) Accumulate(message[other].data(), rest.data());
      }
      outside[c].resize(n3_);
      Message(rest.data(), stencils_[c], -1, outside[c].data());
    }
  }
  result.confidence.resize(num_joints);
  for (int j = 0; j < num_joints; ++j) {
    const float at_map = multiply() ? energy[j][result.states[j]] * outside[j][result.states[j]]
                                    : energy[j][result.states[j]] + outside[j][result.states[j]];
    double sum = 0.0;
    for (int q = 0; q < n3_; ++q) {
      if (multiply()) {
        sum += std::max(0.0f, energy[j][q] * outside[j][q]);
      } else {
        const float m = energy[j][q] + outside[j][q] - at_map;
        if (m > -40.0f) sum += std::exp(static_cast<double>(m));
      }
    }
    result.confidence[j] = multiply() ? (sum > 0.0 ? at_map / sum : 0.0) : 1.0 / sum;
  }
  return result;
}

}  // namespace

int Stencil::Radius() const {
  int r = 0;
  for (const Eigen::Vector3i& d : offsets) r = std::max(r, d.cwiseAbs().maxCoeff());
  return r;
}

Stencil MakeLimbStencil(double spacing_mm, double length_mm, double tolerance_mm, Domain domain,
                        LimbPotentialFn potential, const void* context, int max_radius) {
  Stencil stencil;
  const double reach = std::ceil((length_mm + tolerance_mm) / spacing_mm);
  const int r = static_cast<int>(std::min<double>(reach, std::max(max_radius, 0)));
  for (int dz = -r; dz <= r; ++dz) {
    for (int dy = -r; dy <= r; ++dy) {
      for (int dx = -r; dx <= r; ++dx) {
        const Eigen::Vector3d offset_mm = spacing_mm * Eigen::Vector3d(dx, dy, dz);
        if (!(std::abs(offset_mm.norm() - length_mm) <= tolerance_mm)) continue;
        double value = domain == Domain::kLog ? 0.0 : 1.0;
        if (potential != nullptr) value = potential(offset_mm, context);
        if (domain == Domain::kLog && !(value > -std::numeric_limits<double>::infinity())) {
          continue;
        }
        stencil.offsets.emplace_back(dx, dy, dz);
        stencil.values.push_back(static_cast<float>(value));
      }
    }
  }
  return stencil;
}

std::vector<int> TopologicalOrder(const std::vector<int>& parents) {
  const int num_joints = static_cast<int>(parents.size());
  if (num_joints == 0 || parents[0] != -1) return {};
  std::vector<std::vector<int>> children(num_joints);
  for (int j = 1; j < num_joints; ++j) {
    if (parents[j] < 0 || parents[j] >= num_joints || parents[j] == j) return {};
    children[parents[j]].push_back(j);
  }
  std::vector<int> order;
  std::deque<int> queue = {0};
  while (!queue.empty()) {
    const int j = queue.front();
    queue.pop_front();
    order.push_back(j);
    for (int c : children[j]) queue.push_back(c);
  }
  if (static_cast<int>(order.size()) != num_joints) return {};
  return order;
}

absl::StatusOr<TreeResult> SolveGridTree(int n, const std::vector<int>& parents,
                                         const std::vector<std::vector<float>>& unary,
                                         const std::vector<Stencil>& stencils, Domain domain,
                                         bool with_confidence, GridWorkspace* workspace) {
  const size_t n3 = static_cast<size_t>(n) * n * n;
  if (n < 1 || unary.size() != parents.size() || stencils.size() != parents.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("psm: grid tree with ", parents.size(), " joints got ", unary.size(),
                     " unary volumes and ", stencils.size(), " stencils (grid side ", n, ")"));
  }
  for (const auto& u : unary) {
    if (u.size() != n3) {
      return absl::InvalidArgumentError(
          absl::StrCat("psm: a unary volume has ", u.size(), " bins, expected ", n3));
    }
  }
  std::shared_ptr<GridWorkspace> local;
  if (workspace == nullptr) {
    local = NewGridWorkspace();
    workspace = local.get();
  }
  GridTreeSolver solver(n, parents, stencils, domain, workspace);
  return solver.Solve(unary, with_confidence);
}

absl::StatusOr<TreeResult> SolveDenseTree(const std::vector<int>& parents,
                                          const std::vector<std::vector<float>>& unary,
                                          const std::vector<std::vector<float>>& pairwise,
                                          Domain domain) {
  const int num_joints = static_cast<int>(parents.size());
  const std::vector<int> order = TopologicalOrder(parents);
  if (order.empty() || unary.size() != parents.size() || pairwise.size() != parents.size()) {
    return absl::InvalidArgumentError("psm: malformed candidate-set tree");
  }
  for (int j = 1; j < num_joints; ++j) {
    if (pairwise[j].size() != unary[parents[j]].size() * unary[j].size()) {
      return absl::InvalidArgumentError(absl::StrCat("psm: pairwise table of joint ", j, " has ",
                                                     pairwise[j].size(), " entries, expected ",
                                                     unary[parents[j]].size() * unary[j].size()));
    }
  }
  const bool multiply = domain == Domain::kSignedProduct;
  std::vector<std::vector<float>> energy(num_joints);
  std::vector<std::vector<int>> argmax(num_joints);  // argmax[c][parent state]
  for (int i = num_joints - 1; i >= 0; --i) {
    const int j = order[i];
    if (energy[j].empty())
      energy[j] = unary[j];
    else {
      for (size_t a = 0; a < energy[j].size(); ++a) {
        energy[j][a] = multiply ? energy[j][a] * unary[j][a] : energy[j][a] + unary[j][a];
      }
    }
    if (j == 0) break;
    const int p = parents[j];
    const size_t kp = unary[p].size(), kc = unary[j].size();
    if (energy[p].empty()) energy[p].assign(kp, multiply ? 1.0f : 0.0f);
    argmax[j].assign(kp, 0);
    for (size_t a = 0; a < kp; ++a) {
      float best = kNegInf;
      int best_b = 0;
      for (size_t b = 0; b < kc; ++b) {
        const float w = pairwise[j][a * kc + b];
        const float v = multiply ? w * energy[j][b] : w + energy[j][b];
        if (v > best) {
          best = v;
          best_b = static_cast<int>(b);
        }
      }
      argmax[j][a] = best_b;
      energy[p][a] = multiply ? energy[p][a] * best : energy[p][a] + best;
    }
  }
  TreeResult result;
  result.states.assign(num_joints, 0);
  int best = 0;
  for (size_t a = 1; a < energy[0].size(); ++a) {
    if (energy[0][a] > energy[0][best]) best = static_cast<int>(a);
  }
  if (!multiply && !(energy[0][best] > kNegInf)) {
    return absl::NotFoundError("psm: no candidate pose has a finite score");
  }
  result.states[0] = best;
  result.score = energy[0][best];
  for (int i = 1; i < num_joints; ++i) {
    const int c = order[i];
    result.states[c] = argmax[c][result.states[parents[c]]];
  }
  return result;
}

}  // namespace orpose::psm
