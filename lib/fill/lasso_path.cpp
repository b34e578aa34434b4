#include "lasso_path.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ban/error.hpp"

namespace ban::fill_detail {

namespace {

using Eigen::Index;
using Eigen::MatrixXd;
using Eigen::VectorXd;

// The active atoms with their signs, the Cholesky factor L of their Gram block G_AA, and their
// columns of G side by side (for G[:, A] w in one product). Its buffers are allocated once and
// reused by every column (clear() between them).
class ActiveSet {
 public:
  ActiveSet(const MatrixXd& G, Index capacity)
      : G_(G), L_(capacity, capacity), GA_(G.rows(), capacity), w_(capacity), g_(G.rows()) {}

  void clear() {
    atoms_.clear();
    signs_.clear();
  }

  Index size() const { return static_cast<Index>(atoms_.size()); }
  Index atom(Index i) const { return atoms_[static_cast<std::size_t>(i)]; }

  // Adds atom j with sign s; false (nothing added) when the set is full or j is, to 1e-9 of its
  // squared norm, a combination of the active atoms.
  bool add(Index j, double s) {
    const Index k = size();
    const double gjj = G_(j, j);
    if (k == L_.rows() || !(gjj > 0.0)) return false;
    VectorXd l(k);
    for (Index i = 0; i < k; ++i) l(i) = G_(atom(i), j);
    if (k) L_.topLeftCorner(k, k).triangularView<Eigen::Lower>().solveInPlace(l);
    const double d2 = gjj - l.squaredNorm();
    if (!(d2 > 1e-9 * gjj)) return false;
    L_.block(k, 0, 1, k) = l.transpose();
    L_(k, k) = std::sqrt(d2);
    GA_.col(k) = G_.col(j);
    atoms_.push_back(j);
    signs_.push_back(s);
    return true;
  }

  // Removes the i-th active atom and refactors G_AA (it stays positive definite).
  void remove(Index i) {
    const Index k = size();
    for (Index c = i; c + 1 < k; ++c) GA_.col(c) = GA_.col(c + 1);
    atoms_.erase(atoms_.begin() + i);
    signs_.erase(signs_.begin() + i);
    MatrixXd block(k - 1, k - 1);
    for (Index r = 0; r < k - 1; ++r)
      for (Index c = 0; c < k - 1; ++c) block(r, c) = G_(atom(r), atom(c));
    L_.topLeftCorner(k - 1, k - 1) = Eigen::LLT<MatrixXd>(block).matrixL();
  }

  // The equiangular direction w (G_AA w = signs, one entry per active atom) and G[:, A] w, in
  // the set's buffers (valid until the next call).
  void solve_direction() {
    const Index k = size();
    auto w = w_.head(k);
    w = Eigen::Map<const VectorXd>(signs_.data(), k);
    const auto L = L_.topLeftCorner(k, k).triangularView<Eigen::Lower>();
    L.solveInPlace(w);
    L.transpose().solveInPlace(w);
    g_.noalias() = GA_.leftCols(k) * w;
  }
  double w(Index i) const { return w_(i); }
  const VectorXd& g() const { return g_; }

 private:
  const MatrixXd& G_;
  MatrixXd L_, GA_;
  VectorXd w_, g_;
  std::vector<Index> atoms_;
  std::vector<double> signs_;
};

// The breakpoint nearest along the direction: the step gamma, and the atom that joins
// (join >= 0) or the active position that leaves (drop >= 0); neither when the target comes first.
struct Breakpoint {
  double gamma;
  Index join = -1, drop = -1;
};

Breakpoint next_breakpoint(const VectorXd& a, const VectorXd& c, const ActiveSet& set,
                           const std::vector<char>& inactive, Index skip, double lambda, double target) {
  const VectorXd& g = set.g();
  Breakpoint b{lambda - target};
  for (Index j = 0; j < c.size(); ++j) {
    if (!inactive[static_cast<std::size_t>(j)] || j == skip) continue;
    // |c_j - gamma g_j| reaches lambda - gamma (the active atoms' common correlation).
    for (const double s : {1.0, -1.0}) {
      const double denom = 1.0 - s * g(j);
      if (!(denom > 1e-12)) continue;
      // t = num / denom < gamma is tested without the division first (denom > 0; the slack keeps
      // every atom the exact test below would take, so the result is the same, faster).
      const double num = lambda - s * c(j);
      if (num > b.gamma * denom * (1.0 + 1e-9)) continue;
      const double t = num / denom;
      if (t >= 0.0 && t < b.gamma) b = {t, j, -1};
    }
  }
  for (Index i = 0; i < set.size(); ++i) {
    if (set.w(i) == 0.0) continue;
    const double t = -a(set.atom(i)) / set.w(i);  // the code crosses zero
    if (t > 0.0 && t < b.gamma) b = {t, -1, i};
  }
  return b;
}

// One column's codes: the lasso path from the largest correlation down to lambda_rel of it.
// `set` is the workspace over the column's Gram matrix (cleared here).
VectorXd path_column(ActiveSet& set, const VectorXd& c0, double lambda_rel, Index capacity) {
  const Index N = c0.size();
  VectorXd a = VectorXd::Zero(N), c = c0;
  Index first = 0;
  double lambda = c0.cwiseAbs().maxCoeff(&first);
  const double target = lambda_rel * lambda;
  set.clear();
  std::vector<char> inactive(static_cast<std::size_t>(N), 1);
  if (!(lambda > 0.0) || !set.add(first, c0(first) > 0.0 ? 1.0 : -1.0)) return a;
  inactive[static_cast<std::size_t>(first)] = 0;
  const Index max_steps = 8 * capacity + 64;  // the path has at most a few breakpoints per atom
  Index just_left = -1;  // an atom that has just left sits at the boundary: it may not rejoin at once
  for (Index step = 0; step < max_steps && lambda > target && set.size() > 0; ++step) {
    set.solve_direction();
    const Breakpoint b = next_breakpoint(a, c, set, inactive, just_left, lambda, target);
    just_left = -1;
    for (Index i = 0; i < set.size(); ++i) a(set.atom(i)) += b.gamma * set.w(i);
    c.noalias() -= b.gamma * set.g();
    lambda -= b.gamma;
    if (b.drop >= 0) {
      const Index j = set.atom(b.drop);
      a(j) = 0.0;
      set.remove(b.drop);
      inactive[static_cast<std::size_t>(j)] = 1;
      just_left = j;
    } else if (b.join >= 0) {
      inactive[static_cast<std::size_t>(b.join)] = 0;  // joins, or is barred as dependent
      set.add(b.join, c(b.join) > 0.0 ? 1.0 : -1.0);
    } else {
      break;  // reached the target
    }
  }
  return a;
}

}  // namespace

MatrixXd lasso_path_codes(const MatrixXd& D, const MatrixXd& Y, double lambda) {
  if (D.rows() != Y.rows()) throw ArgumentError("lasso path: the dictionary and the observations differ in rows");
  if (!(lambda > 0.0)) throw ArgumentError("lasso path: lambda must be positive");
  MatrixXd G = MatrixXd::Zero(D.cols(), D.cols());
  G.selfadjointView<Eigen::Lower>().rankUpdate(D.transpose());
  G.triangularView<Eigen::StrictlyUpper>() = G.transpose();
  const MatrixXd C0 = D.transpose() * Y;
  const Index capacity = std::min(D.rows(), D.cols());
  ActiveSet set(G, capacity);
  MatrixXd A(D.cols(), Y.cols());
  for (Index b = 0; b < Y.cols(); ++b) A.col(b) = path_column(set, C0.col(b), lambda, capacity);
  return A;
}

}  // namespace ban::fill_detail
