#ifndef ORPOSE_SOLVERS_PSM_GRID_H_
#define ORPOSE_SOLVERS_PSM_GRID_H_

// The inference engine of the pictorial structure model (solvers/psm_solver.h): exact
// max-product over a kinematic tree whose joints take discrete states.
//
// Two state spaces:
//   - a regular grid of n × n × n bins shared by all joints (the first level); the pairwise
//     term of a limb depends only on the bin offset d = child − parent, so it is a stencil:
//     the short list of offsets where the potential is not "impossible", with their values;
//   - a small candidate set per joint with a dense K_parent × K_child pairwise table (the
//     recursive levels, K = 8 for 2 × 2 × 2 candidates).
//
// Two domains for the scores:
//   - kLog: scores are log-potentials, max-product is max-sum, "impossible" is −inf;
//   - kSignedProduct: the reference code's arithmetic, potentials multiplied as they are
//     (the orientation cosine may be negative); a child state outside the stencil has
//     potential 0 and takes part in the max, as the reference's dense masked matrix does.
//
// Ties are broken towards the lowest state index (linear bin index (z·n + y)·n + x).

#include <limits>
#include <memory>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"

namespace orpose::psm {

enum class Domain { kLog, kSignedProduct };

// The pairwise term of one limb on the regular grid, as bin offsets (child − parent) and
// potentials, sorted by (dz, dy, dx) so that scanning it visits child bins in index order.
struct Stencil {
  std::vector<Eigen::Vector3i> offsets;
  std::vector<float> values;  // log-potential (kLog) or potential (kSignedProduct)
  int Radius() const;         // max |component| over the offsets, 0 when empty
};

// Potential of a limb whose child sits at `offset_mm` from its parent; return −inf (kLog)
// or 0 (kSignedProduct) for "impossible". The function must not depend on anything else.
using LimbPotentialFn = double (*)(const Eigen::Vector3d& offset_mm, const void* context);

// Every offset d with |spacing·‖d‖ − length| <= tolerance (the hard limb-length potential),
// valued by `potential` (null: 0 in kLog, 1 in kSignedProduct); in kLog offsets valued −inf
// are left out. Only offsets with every |component| <= max_radius are listed (n − 1 on an
// n³ grid: no longer offset joins two bins), which bounds the stencil to (2n − 1)³ entries
// whatever the spacing.
Stencil MakeLimbStencil(double spacing_mm, double length_mm, double tolerance_mm, Domain domain,
                        LimbPotentialFn potential, const void* context,
                        int max_radius = std::numeric_limits<int>::max());

// A tree over joints 0..J−1: parents[0] == −1, parents[j] < j is not required, but the tree
// must be connected and rooted at joint 0.
struct TreeResult {
  std::vector<int> states;         // per joint, the MAP state
  double score = 0.0;              // the maximum of the total score (log or product)
  std::vector<double> confidence;  // per joint: max-marginal at the MAP state over the sum of
                                   // the max-marginals of all states (exp of them in kLog);
                                   // empty when not asked for
};

// Buffers of SolveGridTree kept between calls (not shared between threads).
struct GridWorkspace;
std::shared_ptr<GridWorkspace> NewGridWorkspace();

// Regular-grid tree DP. unary[j] has n³ scores; stencils[j] is the limb parents[j] → j
// (stencils[0] unused). NotFound when no configuration has a finite (kLog) or positive
// (kSignedProduct) score.
absl::StatusOr<TreeResult> SolveGridTree(int n, const std::vector<int>& parents,
                                         const std::vector<std::vector<float>>& unary,
                                         const std::vector<Stencil>& stencils, Domain domain,
                                         bool with_confidence, GridWorkspace* workspace = nullptr);

// Candidate-set tree DP. unary[j] has K_j scores; pairwise[j] is the K_parent × K_j table of
// limb parents[j] → j, row-major by parent state (pairwise[0] unused). In kLog NotFound when
// the best score is −inf; in kSignedProduct the argmax is returned whatever its sign (as the
// reference does).
absl::StatusOr<TreeResult> SolveDenseTree(const std::vector<int>& parents,
                                          const std::vector<std::vector<float>>& unary,
                                          const std::vector<std::vector<float>>& pairwise,
                                          Domain domain);

// Joints in an order where each parent comes before its children (breadth-first from 0);
// empty when `parents` is not a tree rooted at 0.
std::vector<int> TopologicalOrder(const std::vector<int>& parents);

}  // namespace orpose::psm

#endif  // ORPOSE_SOLVERS_PSM_GRID_H_
