#include "solvers/psm_grid.h"

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "gtest/gtest.h"

namespace orpose::psm {
namespace {

constexpr double kNegInf = -std::numeric_limits<double>::infinity();

// A small tree: 0 → 1, 0 → 2, 2 → 3.
const std::vector<int> kParents = {-1, 0, 0, 2};

Eigen::Vector3i Bin(int s, int n) { return Eigen::Vector3i(s % n, (s / n) % n, s / (n * n)); }

// An arbitrary, asymmetric function of the offset (so that direction matters).
double TiltPotential(const Eigen::Vector3d& offset_mm, const void* context) {
  const double gain = *static_cast<const double*>(context);
  return gain * (0.3 * offset_mm.z() - 0.2 * std::abs(offset_mm.x()) + 0.05 * offset_mm.y());
}

// A signed "cosine" with a fixed direction, as the reference's orientation term.
double SignedCosine(const Eigen::Vector3d& offset_mm, const void* context) {
  const Eigen::Vector3d direction = Eigen::Vector3d(1.0, 2.0, -0.5).normalized();
  return offset_mm.normalized().dot(direction);
}

// The pairwise value of a stencil at offset d, or `missing` when d is not in it.
double Lookup(const Stencil& stencil, const Eigen::Vector3i& d, double missing) {
  for (size_t k = 0; k < stencil.offsets.size(); ++k) {
    if (stencil.offsets[k] == d) return stencil.values[k];
  }
  return missing;
}

struct BruteForce {
  double best = kNegInf;
  std::vector<int> states;
  std::vector<std::vector<double>> max_marginal;  // [joint][state]
};

// Enumerates every configuration of the 4-joint tree on an n³ grid.
BruteForce Enumerate(int n, const std::vector<std::vector<float>>& unary,
                     const std::vector<Stencil>& stencils, Domain domain) {
  const int n3 = n * n * n;
  const bool multiply = domain == Domain::kSignedProduct;
  const double missing = multiply ? 0.0 : kNegInf;
  // pair[j][p * n3 + c]: the pairwise value of limb parents[j] → j.
  std::vector<std::vector<double>> pair(4);
  for (int j = 1; j < 4; ++j) {
    pair[j].resize(static_cast<size_t>(n3) * n3);
    for (int p = 0; p < n3; ++p) {
      for (int c = 0; c < n3; ++c) {
        pair[j][static_cast<size_t>(p) * n3 + c] =
            Lookup(stencils[j], Bin(c, n) - Bin(p, n), missing);
      }
    }
  }
  BruteForce result;
  result.max_marginal.assign(4, std::vector<double>(n3, multiply ? -1e300 : kNegInf));
  std::vector<int> s(4);
  for (s[0] = 0; s[0] < n3; ++s[0]) {
    for (s[1] = 0; s[1] < n3; ++s[1]) {
      for (s[2] = 0; s[2] < n3; ++s[2]) {
        for (s[3] = 0; s[3] < n3; ++s[3]) {
          double score = multiply ? 1.0 : 0.0;
          for (int j = 0; j < 4; ++j) {
            const double u = unary[j][s[j]];
            score = multiply ? score * u : score + u;
            if (j > 0) {
              const double w = pair[j][static_cast<size_t>(s[kParents[j]]) * n3 + s[j]];
              score = multiply ? score * w : score + w;
            }
          }
          if (score > result.best) {
            result.best = score;
            result.states = s;
          }
          for (int j = 0; j < 4; ++j) {
            result.max_marginal[j][s[j]] = std::max(result.max_marginal[j][s[j]], score);
          }
        }
      }
    }
  }
  return result;
}

TEST(PsmGridTest, StencilHoldsExactlyTheOffsetsWithinTolerance) {
  const Stencil stencil = MakeLimbStencil(100.0, 250.0, 60.0, Domain::kLog, nullptr, nullptr);
  ASSERT_FALSE(stencil.offsets.empty());
  int expected = 0;
  for (int dz = -4; dz <= 4; ++dz) {
    for (int dy = -4; dy <= 4; ++dy) {
      for (int dx = -4; dx <= 4; ++dx) {
        const double length = 100.0 * std::sqrt(dx * dx + dy * dy + dz * dz);
        expected += std::abs(length - 250.0) <= 60.0;
      }
    }
  }
  EXPECT_EQ(static_cast<int>(stencil.offsets.size()), expected);
  for (size_t k = 0; k < stencil.offsets.size(); ++k) {
    EXPECT_LE(std::abs(100.0 * stencil.offsets[k].cast<double>().norm() - 250.0), 60.0);
    EXPECT_EQ(stencil.values[k], 0.0f);
    if (k > 0) {  // sorted by (dz, dy, dx)
      const Eigen::Vector3i& a = stencil.offsets[k - 1];
      const Eigen::Vector3i& b = stencil.offsets[k];
      EXPECT_TRUE(std::make_tuple(a.z(), a.y(), a.x()) < std::make_tuple(b.z(), b.y(), b.x()));
    }
  }
  EXPECT_EQ(stencil.Radius(), 3);
}

TEST(PsmGridTest, LogDomainEqualsBruteForceMaxProduct) {
  const int n = 4;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> value(-3.0f, 0.0f);
  std::vector<std::vector<float>> unary(4, std::vector<float>(n * n * n));
  for (auto& u : unary) {
    for (float& x : u) x = value(rng);
  }
  unary[3][5] = -std::numeric_limits<float>::infinity();  // a bin without evidence
  const double gain = 0.7;
  std::vector<Stencil> stencils(4);
  stencils[1] = MakeLimbStencil(1.0, 1.5, 0.8, Domain::kLog, &TiltPotential, &gain);
  stencils[2] = MakeLimbStencil(1.0, 1.0, 0.5, Domain::kLog, nullptr, nullptr);
  stencils[3] = MakeLimbStencil(1.0, 2.0, 0.6, Domain::kLog, &TiltPotential, &gain);

  const BruteForce brute = Enumerate(n, unary, stencils, Domain::kLog);
  auto result = SolveGridTree(n, kParents, unary, stencils, Domain::kLog, true);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_NEAR(result->score, brute.best, 1e-4);
  EXPECT_EQ(result->states, brute.states);
  ASSERT_EQ(result->confidence.size(), 4u);
  for (int j = 0; j < 4; ++j) {
    double sum = 0.0;
    for (double m : brute.max_marginal[j]) {
      if (m > kNegInf) sum += std::exp(m - brute.best);
    }
    EXPECT_NEAR(result->confidence[j], 1.0 / sum, 1e-4) << "joint " << j;
    EXPECT_GT(result->confidence[j], 0.0);
    EXPECT_LE(result->confidence[j], 1.0 + 1e-9);
  }
}

TEST(PsmGridTest, SignedProductStencilsEqualTheReferenceDenseMatrices) {
  const int n = 4;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> value(0.05f, 1.0f);
  std::vector<std::vector<float>> unary(4, std::vector<float>(n * n * n));
  for (auto& u : unary) {
    for (float& x : u) x = value(rng);
  }
  std::vector<Stencil> stencils(4);
  stencils[1] = MakeLimbStencil(1.0, 1.5, 0.8, Domain::kSignedProduct, &SignedCosine, nullptr);
  stencils[2] = MakeLimbStencil(1.0, 1.0, 0.5, Domain::kSignedProduct, nullptr, nullptr);
  stencils[3] = MakeLimbStencil(1.0, 2.0, 0.6, Domain::kSignedProduct, &SignedCosine, nullptr);
  bool has_negative = false;
  for (float v : stencils[1].values) has_negative |= v < 0.0f;
  ASSERT_TRUE(has_negative);

  // The reference's arithmetic: dense n³ × n³ masked matrices, ψ = 0 off the limb shell.
  const int n3 = n * n * n;
  std::vector<std::vector<float>> dense(4);
  for (int j = 1; j < 4; ++j) {
    dense[j].resize(static_cast<size_t>(n3) * n3);
    for (int p = 0; p < n3; ++p) {
      for (int c = 0; c < n3; ++c) {
        dense[j][static_cast<size_t>(p) * n3 + c] =
            static_cast<float>(Lookup(stencils[j], Bin(c, n) - Bin(p, n), 0.0));
      }
    }
  }
  auto reference = SolveDenseTree(kParents, unary, dense, Domain::kSignedProduct);
  ASSERT_TRUE(reference.ok()) << reference.status();
  auto result = SolveGridTree(n, kParents, unary, stencils, Domain::kSignedProduct, true);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_NEAR(result->score, reference->score, 1e-5 * std::abs(reference->score));
  EXPECT_EQ(result->states, reference->states);
  for (int j = 0; j < 4; ++j) {
    EXPECT_GT(result->confidence[j], 0.0);
    EXPECT_LE(result->confidence[j], 1.0 + 1e-9);
  }
}

TEST(PsmGridTest, NoFeasibleConfigurationIsNotFound) {
  const int n = 3;
  std::vector<std::vector<float>> unary(4, std::vector<float>(n * n * n, 0.0f));
  unary[2].assign(n * n * n, -std::numeric_limits<float>::infinity());
  std::vector<Stencil> stencils(4);
  for (int j = 1; j < 4; ++j)
    stencils[j] = MakeLimbStencil(1.0, 1.0, 0.1, Domain::kLog, nullptr, nullptr);
  auto result = SolveGridTree(n, kParents, unary, stencils, Domain::kLog, false);
  EXPECT_EQ(result.status().code(), absl::StatusCode::kNotFound);

  // Feasible unaries but a limb longer than the grid can hold.
  unary[2].assign(n * n * n, 0.0f);
  stencils[3] = MakeLimbStencil(1.0, 10.0, 0.1, Domain::kLog, nullptr, nullptr);
  result = SolveGridTree(n, kParents, unary, stencils, Domain::kLog, false);
  EXPECT_EQ(result.status().code(), absl::StatusCode::kNotFound);
}

TEST(PsmGridTest, TiesGoToTheLowestIndex) {
  const int n = 3;
  std::vector<std::vector<float>> unary(4, std::vector<float>(n * n * n, 0.0f));
  std::vector<Stencil> stencils(4);
  for (int j = 1; j < 4; ++j)
    stencils[j] = MakeLimbStencil(1.0, 1.0, 0.01, Domain::kLog, nullptr, nullptr);
  auto result = SolveGridTree(n, kParents, unary, stencils, Domain::kLog, false);
  ASSERT_TRUE(result.ok());
  // Every configuration with unit limbs ties: root bin 0, each child the lowest neighbour.
  EXPECT_EQ(result->states[0], 0);
  EXPECT_EQ(result->states[1], 1);
  EXPECT_EQ(result->states[2], 1);
  EXPECT_EQ(result->states[3], 0);
}

TEST(PsmGridTest, DenseTreeEqualsBruteForce) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<float> value(-2.0f, 1.0f);
  const int k = 5;
  std::vector<std::vector<float>> unary(4, std::vector<float>(k)), pairwise(4);
  for (auto& u : unary) {
    for (float& x : u) x = value(rng);
  }
  for (int j = 1; j < 4; ++j) {
    pairwise[j].resize(k * k);
    for (float& x : pairwise[j]) x = value(rng);
  }
  pairwise[3][7] = -std::numeric_limits<float>::infinity();
  for (Domain domain : {Domain::kLog, Domain::kSignedProduct}) {
    const bool multiply = domain == Domain::kSignedProduct;
    double best = -1e300;
    std::vector<int> best_states, s(4);
    for (s[0] = 0; s[0] < k; ++s[0]) {
      for (s[1] = 0; s[1] < k; ++s[1]) {
        for (s[2] = 0; s[2] < k; ++s[2]) {
          for (s[3] = 0; s[3] < k; ++s[3]) {
            double score = multiply ? 1.0 : 0.0;
            for (int j = 0; j < 4; ++j) {
              double u = unary[j][s[j]];
              score = multiply ? score * u : score + u;
              if (j > 0) {
                double w = pairwise[j][s[kParents[j]] * k + s[j]];
                if (multiply && std::isinf(w)) w = 0.0;
                score = multiply ? score * w : score + w;
              }
            }
            if (score > best) {
              best = score;
              best_states = s;
            }
          }
        }
      }
    }
    std::vector<std::vector<float>> pw = pairwise;
    if (multiply) pw[3][7] = 0.0f;
    auto result = SolveDenseTree(kParents, unary, pw, domain);
    ASSERT_TRUE(result.ok()) << result.status();
    if (!multiply) {
      // Max-sum is exact for trees.
      EXPECT_NEAR(result->score, best, 1e-4);
      EXPECT_EQ(result->states, best_states);
    } else {
      // With signed potentials the per-joint max of the reference is not the joint max: the
      // result is what the authors' recursion gives, which is at most the true maximum.
      EXPECT_LE(result->score, best + 1e-4);
    }
  }
}

TEST(PsmGridTest, MalformedTreeIsRejected) {
  EXPECT_TRUE(TopologicalOrder({0, 0}).empty());
  EXPECT_TRUE(TopologicalOrder({-1, 2, 1}).empty());  // a cycle not reaching the root
  EXPECT_EQ(TopologicalOrder({-1, 0, 1, 0}), (std::vector<int>{0, 1, 3, 2}));
  std::vector<std::vector<float>> unary(2, std::vector<float>(8, 0.0f));
  std::vector<Stencil> stencils(2);
  EXPECT_EQ(SolveGridTree(3, {-1, 0}, unary, stencils, Domain::kLog, false).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace orpose::psm

namespace orpose::psm {
namespace {

// The uniform-stencil fast path (a limb whose pairwise values are all equal: a running max
// over x-runs) against the generic kernel, at orpsm's sizes: 16³ bins of 133 mm, ε = 150 mm,
// a totalcapture16-like tree, broad multi-modal unaries with zero (−∞) regions. A value of
// −1e-30 in a copy of each stencil (absorbed in float sums) forces the generic kernel.
TEST(PsmGridTest, UniformStencilFastPathEqualsTheGenericKernel) {
  const int n = 16;
  const std::vector<int> parents = {-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 8, 10, 11, 8, 13, 14};
  const std::vector<double> lengths = {0,   100, 420, 400, 100, 420, 400, 250,
                                       250, 200, 150, 280, 250, 150, 280, 250};
  const int num_joints = static_cast<int>(parents.size());
  const double spacing = 2000.0 / (n - 1);
  auto fast_workspace = NewGridWorkspace();
  auto generic_workspace = NewGridWorkspace();
  int solved = 0;
  for (int trial = 0; trial < 8; ++trial) {
    std::mt19937_64 rng(1000 + trial);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    std::vector<std::vector<float>> unary(num_joints, std::vector<float>(n * n * n));
    for (int joint = 0; joint < num_joints; ++joint) {
      Eigen::Vector3d centre[3];
      double width[3], amplitude[3];
      for (int m = 0; m < 3; ++m) {
        centre[m] = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)) * (n - 1);
        width[m] = n * (0.05 + 0.3 * uniform(rng));
        amplitude[m] = 0.1 + uniform(rng);
      }
      const double floor = uniform(rng) < 0.5 ? 0.0 : 1e-3;
      for (int s = 0; s < n * n * n; ++s) {
        const Eigen::Vector3d p = Bin(s, n).cast<double>();
        double value = 0.0;
        for (int m = 0; m < 3; ++m) {
          value += amplitude[m] * std::exp(-(p - centre[m]).squaredNorm() /
                                           (2.0 * width[m] * width[m]));
        }
        unary[joint][s] = value > floor ? std::log(static_cast<float>(value))
                                        : -std::numeric_limits<float>::infinity();
      }
    }
    std::vector<Stencil> fast(num_joints), generic(num_joints);
    for (int joint = 1; joint < num_joints; ++joint) {
      fast[joint] = MakeLimbStencil(spacing, lengths[joint] * (0.8 + 0.4 * uniform(rng)), 150.0,
                                    Domain::kLog, nullptr, nullptr);
      generic[joint] = fast[joint];
      if (!generic[joint].values.empty()) generic[joint].values.back() = -1e-30f;
    }
    auto a = SolveGridTree(n, parents, unary, fast, Domain::kLog, true, fast_workspace.get());
    auto b = SolveGridTree(n, parents, unary, generic, Domain::kLog, true,
                           generic_workspace.get());
    ASSERT_EQ(a.ok(), b.ok()) << "trial " << trial;
    if (!a.ok()) continue;
    ++solved;
    EXPECT_EQ(a->score, b->score) << "trial " << trial;
    EXPECT_EQ(a->states, b->states) << "trial " << trial;
    for (int joint = 0; joint < num_joints; ++joint) {
      EXPECT_NEAR(a->confidence[joint], b->confidence[joint], 1e-6) << "trial " << trial;
    }
  }
  EXPECT_GT(solved, 4);
}

}  // namespace
}  // namespace orpose::psm
