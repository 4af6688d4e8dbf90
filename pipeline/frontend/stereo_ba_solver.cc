#include "pipeline/frontend/stereo_ba_solver.h"

#include <ceres/product_manifold.h>

#include <Eigen/Cholesky>
#include <Eigen/CholmodSupport>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <utility>

#include "pipeline/core/parallel_slices.h"

namespace vismap::frontend {

namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix63d = Eigen::Matrix<double, 6, 3>;
using Matrix26d = Eigen::Matrix<double, 2, 6>;
using Matrix23d = Eigen::Matrix<double, 2, 3>;
using Matrix66r = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
using PoseManifold = ceres::ProductManifold<ceres::EigenQuaternionManifold, ceres::EuclideanManifold<3>>;

// Ceres's LevenbergMarquardtStrategy constants (Solver::Options defaults).
constexpr double kMinDiagonal = 1e-6, kMaxDiagonal = 1e32, kMaxRadius = 1e16, kMinRadius = 1e-32;
constexpr double kMinRelativeDecrease = 1e-3;
constexpr int kMaxConsecutiveInvalidSteps = 5;

// The problem's structure, fixed for one solve: which poses are free, each point's terms and
// its (point, free pose) blocks W of J_point^T J_pose, in term order.
struct Structure {
  std::vector<int> free_slot;  // per pose: index among the free poses, or -1
  int num_free = 0;
  std::vector<int> point_begin;  // the points' W entries are [point_begin[j], point_begin[j + 1])
  std::vector<int> w_slot;       // per W entry: the free slot
  std::vector<int> term_w;       // per term: its W entry, or -1 for a fixed pose
  std::vector<bool> point_active, pose_active;  // in some term (or factor): in Ceres's program
  // The terms of each point and of each free slot, ascending: [begin[j], begin[j + 1]).
  std::vector<int> point_terms, point_terms_begin;
  std::vector<int> slot_terms, slot_terms_begin;
  // With more than kMaxDenseReducedPoses free poses (full BA) the reduced system is block
  // sparse: its lower off-diagonal blocks (row slot > column slot) that a point or a factor
  // couples, and the block of each coupling in the order Step adds them (-1: a diagonal block).
  bool sparse_reduced = false;
  std::vector<std::pair<int, int>> off_blocks;
  std::vector<int> factor_block;  // per factor with two free poses, in factor order
  std::vector<int> pair_block;    // per point, each (a, b > a) of its W entries, in loop order
};

// Free poses up to which the reduced system is a dense matrix (every local BA window); above,
// a sparse one (the full BA's hundreds of keyframes, where a dense Cholesky costs seconds).
constexpr int kMaxDenseReducedPoses = 64;

void BuildSparseReducedPattern(const StereoBaProblem& p, Structure* s) {
  s->sparse_reduced = true;
  std::map<std::pair<int, int>, int> index;
  auto block = [&](int sa, int sb) {
    if (sa == sb) return -1;
    const std::pair<int, int> key = sa > sb ? std::make_pair(sa, sb) : std::make_pair(sb, sa);
    const auto [at, added] = index.emplace(key, static_cast<int>(s->off_blocks.size()));
    if (added) s->off_blocks.push_back(key);
    return at->second;
  };
  for (const StereoBaPoseFactor& f : p.factors) {
    const int sa = s->free_slot[f.a], sb = s->free_slot[f.b];
    if (sa >= 0 && sb >= 0) s->factor_block.push_back(block(sa, sb));
  }
  for (size_t j = 0; j < p.points.size(); ++j) {
    if (!s->point_active[j]) continue;
    for (int a = s->point_begin[j]; a < s->point_begin[j + 1]; ++a)
      for (int b = a + 1; b < s->point_begin[j + 1]; ++b)
        s->pair_block.push_back(block(s->w_slot[a], s->w_slot[b]));
  }
}

Structure BuildStructure(const StereoBaProblem& p) {
  Structure s;
  s.free_slot.assign(p.poses.size(), -1);
  for (size_t i = 0; i < p.poses.size(); ++i) {
    if (!p.pose_fixed[i]) s.free_slot[i] = s.num_free++;
  }
  s.point_active.assign(p.points.size(), false);
  s.pose_active.assign(p.poses.size(), false);
  // Terms by point (stable), then each point's distinct free poses in order of appearance.
  std::vector<int> count(p.points.size() + 1, 0);
  for (const StereoBaTerm& t : p.terms) ++count[t.point + 1];
  for (size_t j = 0; j < p.points.size(); ++j) count[j + 1] += count[j];
  std::vector<int> by_point(p.terms.size());
  std::vector<int> fill(count.begin(), count.end() - 1);
  for (size_t t = 0; t < p.terms.size(); ++t) by_point[fill[p.terms[t].point]++] = static_cast<int>(t);
  s.term_w.assign(p.terms.size(), -1);
  s.point_begin.assign(p.points.size() + 1, 0);
  for (size_t j = 0; j < p.points.size(); ++j) {
    s.point_begin[j] = static_cast<int>(s.w_slot.size());
    for (int k = count[j]; k < count[j + 1]; ++k) {
      const StereoBaTerm& t = p.terms[by_point[k]];
      s.point_active[j] = true;
      s.pose_active[t.pose] = true;
      const int slot = s.free_slot[t.pose];
      if (slot < 0) continue;
      int w = s.point_begin[j];
      while (w < static_cast<int>(s.w_slot.size()) && s.w_slot[w] != slot) ++w;
      if (w == static_cast<int>(s.w_slot.size())) s.w_slot.push_back(slot);
      s.term_w[by_point[k]] = w;
    }
  }
  s.point_begin[p.points.size()] = static_cast<int>(s.w_slot.size());
  s.point_terms = std::move(by_point);
  s.point_terms_begin = std::move(count);
  s.slot_terms_begin.assign(s.num_free + 1, 0);
  for (const StereoBaTerm& t : p.terms) {
    if (s.free_slot[t.pose] >= 0) ++s.slot_terms_begin[s.free_slot[t.pose] + 1];
  }
  for (int i = 0; i < s.num_free; ++i) s.slot_terms_begin[i + 1] += s.slot_terms_begin[i];
  s.slot_terms.resize(s.slot_terms_begin[s.num_free]);
  std::vector<int> slot_fill(s.slot_terms_begin.begin(), s.slot_terms_begin.end() - 1);
  for (size_t t = 0; t < p.terms.size(); ++t) {
    const int slot = s.free_slot[p.terms[t].pose];
    if (slot >= 0) s.slot_terms[slot_fill[slot]++] = static_cast<int>(t);
  }
  for (const StereoBaPoseFactor& f : p.factors) s.pose_active[f.a] = s.pose_active[f.b] = true;
  if (s.num_free > kMaxDenseReducedPoses) BuildSparseReducedPattern(p, &s);
  return s;
}

// The reduced camera system S (Eq. 3.21) as one dense matrix: a local BA window's.
struct DenseReduced {
  Eigen::MatrixXd m;
  explicit DenseReduced(int nf) : m(Eigen::MatrixXd::Zero(6 * nf, 6 * nf)) {}
  Eigen::Block<Eigen::MatrixXd, 6, 6> Diagonal(int i) { return m.block<6, 6>(6 * i, 6 * i); }
  // (block: the sparse form's index, unused here.) Off the diagonal only the lower blocks are
  // summed: each contribution to block (a, b) goes transposed to (b, a) in the same order, so
  // the upper blocks are the lower ones' transposes to the last bit, copied once after the sums.
  void AddPair(int sa, int sb, int /*block*/, const Matrix6d& c) {
    if (sa > sb) {
      m.block<6, 6>(6 * sa, 6 * sb) += c;
    } else {
      m.block<6, 6>(6 * sb, 6 * sa) += c.transpose();
    }
  }
};

// S as its 6x6 blocks: the diagonal ones and Structure::off_blocks, each summed in the order
// the dense matrix's is (the same block values to the last bit).
struct SparseReduced {
  std::vector<Matrix6d> diagonal, off;
  SparseReduced(int nf, size_t off_blocks)
      : diagonal(nf, Matrix6d::Zero()), off(off_blocks, Matrix6d::Zero()) {}
  Matrix6d& Diagonal(int i) { return diagonal[i]; }
  void AddPair(int sa, int sb, int block, const Matrix6d& c) {
    if (block < 0) {
      diagonal[sb] += c.transpose();  // sa == sb: where the dense form adds it
    } else if (sa > sb) {
      off[block] += c;
    } else {
      off[block] += c.transpose();
    }
  }
  // The lower triangle as a sparse matrix, every block's entries present (zeros too), so the
  // pattern is the same at every step.
  Eigen::SparseMatrix<double> Lower(const std::vector<std::pair<int, int>>& off_blocks) const {
    const int n = 6 * static_cast<int>(diagonal.size());
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(21 * diagonal.size() + 36 * off.size());
    for (size_t i = 0; i < diagonal.size(); ++i)
      for (int c = 0; c < 6; ++c)
        for (int r = c; r < 6; ++r)
          entries.emplace_back(6 * static_cast<int>(i) + r, 6 * static_cast<int>(i) + c, diagonal[i](r, c));
    for (size_t k = 0; k < off.size(); ++k)
      for (int c = 0; c < 6; ++c)
        for (int r = 0; r < 6; ++r)
          entries.emplace_back(6 * off_blocks[k].first + r, 6 * off_blocks[k].second + c, off[k](r, c));
    Eigen::SparseMatrix<double> lower(n, n);
    lower.setFromTriplets(entries.begin(), entries.end());
    return lower;
  }
};

// Terms (or points) a thread at least: below, one thread is faster than waking another.
constexpr size_t kMinTermsPerThread = 1000;

// The state x: copies of the pose and point blocks.
struct State {
  std::vector<std::array<double, 7>> poses;
  std::vector<Eigen::Vector3d> points;
};

// The linearization at x: loss-corrected residuals and tangent Jacobians per term and factor,
// and the blocks of J^T J and J^T r.
struct Linearization {
  std::vector<Eigen::Vector2d> r;
  std::vector<Matrix26d> j_pose;  // zero for a fixed pose
  std::vector<Matrix23d> j_point;
  std::vector<Vector6d> factor_r;
  std::vector<Matrix6d> factor_ja, factor_jb;
  std::vector<Matrix6d> u;  // per free pose
  std::vector<Vector6d> g_pose;
  std::vector<Eigen::Matrix3d> v;  // per point
  std::vector<Eigen::Vector3d> g_point;
  std::vector<Matrix63d> w;  // per W entry
  std::vector<Vector6d> d_pose;  // clamped diag(J^T J)
  std::vector<Eigen::Vector3d> d_point;
  double cost = 0.0;
};

class Solver {
 public:
  Solver(const StereoBaProblem& problem, const StereoBaSolverOptions& options)
      : p_(problem), o_(options), s_(BuildStructure(problem)) {
    if (o_.threads > 1 && p_.terms.size() >= 2 * kMinTermsPerThread)
      workers_ = std::make_unique<SliceWorkers>(o_.threads);
    x_.poses.resize(p_.poses.size());
    for (size_t i = 0; i < p_.poses.size(); ++i) std::copy(p_.poses[i], p_.poses[i] + 7, x_.poses[i].begin());
    x_.points.resize(p_.points.size());
    for (size_t j = 0; j < p_.points.size(); ++j) x_.points[j] = Eigen::Map<const Eigen::Vector3d>(p_.points[j]);
  }

  StereoBaSolverSummary Run();

 private:
  // 1/2 rho(|r|^2) of a term's raw residual and the Corrector's scale sqrt(rho').
  void Loss(const Eigen::Vector2d& r, double* cost, double* scale) const {
    const double sq = r.squaredNorm();
    if (p_.tukey_a <= 0.0) {
      *cost = 0.5 * sq;
      *scale = 1.0;
      return;
    }
    const double a2 = p_.tukey_a * p_.tukey_a;  // ceres::TukeyLoss
    if (sq <= a2) {
      const double value = 1.0 - sq / a2;
      *cost = 0.5 * (a2 / 3.0 * (1.0 - value * value * value));
      *scale = value;  // sqrt(rho') with rho' = value^2; rho'' <= 0, so no curvature term
    } else {
      *cost = 0.5 * (a2 / 3.0);
      *scale = 0.0;
    }
  }
  double Cost(const State& x) const;
  void Linearize();
  // The damped step (J^T J + D / radius) delta = -J^T r by the Schur complement; false when
  // the reduced system is not positive definite or the step not finite.
  bool Step(double radius, std::vector<Vector6d>* d_pose, std::vector<Eigen::Vector3d>* d_point) const;
  // The damped reduced system and its right-hand side (and v_inverse_, wv_).
  template <typename Reduced>
  void Reduce(double radius, Reduced* reduced, Eigen::VectorXd* rhs) const;
  double ModelCostChange(const std::vector<Vector6d>& d_pose, const std::vector<Eigen::Vector3d>& d_point) const;
  State Plus(const State& x, const std::vector<Vector6d>& d_pose, const std::vector<Eigen::Vector3d>& d_point) const;
  double GradientMaxNorm() const;
  // |x| and |x - y| over the blocks in Ceres's program (free and in a term or factor).
  void Norms(const State& y, double* x_norm, double* step_norm) const;
  void WriteBack() const {
    for (size_t i = 0; i < p_.poses.size(); ++i) {
      if (s_.free_slot[i] >= 0) std::copy(x_.poses[i].begin(), x_.poses[i].end(), p_.poses[i]);
    }
    for (size_t j = 0; j < p_.points.size(); ++j) Eigen::Map<Eigen::Vector3d>(p_.points[j]) = x_.points[j];
  }

  const StereoBaProblem& p_;
  const StereoBaSolverOptions& o_;
  const Structure s_;
  const PoseManifold manifold_;
  State x_;
  Linearization lin_;
  mutable std::vector<double> term_scratch_;  // per-term values of one pass, summed in order
  mutable std::vector<Eigen::Matrix3d> rotation_scratch_;  // each pose's rotation matrix in one pass
  std::unique_ptr<SliceWorkers> workers_;                  // with threads > 1 and enough terms
  // The sparse reduced system's supernodal Cholesky (CHOLMOD, as Ceres's sparse_schur), its
  // ordering and symbolic factor found once.
  using SparseLlt = Eigen::CholmodSupernodalLLT<Eigen::SparseMatrix<double>, Eigen::Lower>;
  mutable std::unique_ptr<SparseLlt> sparse_llt_;
  // Per W entry W V^-1, and per point the damped V^-1, of the last Step (kept: a full BA's are
  // tens of MB, allocated and faulted in again at every step otherwise).
  mutable std::vector<Matrix63d> wv_;
  mutable std::vector<Eigen::Matrix3d> v_inverse_;

  // Each pose quaternion's toRotationMatrix(), once for all of its terms.
  const std::vector<Eigen::Matrix3d>& Rotations(const State& x) const {
    rotation_scratch_.resize(x.poses.size());
    for (size_t i = 0; i < x.poses.size(); ++i)
      rotation_scratch_[i] = Eigen::Map<const Eigen::Quaterniond>(x.poses[i].data()).toRotationMatrix();
    return rotation_scratch_;
  }

  // body(begin, end) over [0, n) on the workers, or serially.
  template <typename Body>
  void Slices(size_t n, const Body& body) const {
    if (workers_) {
      workers_->Run(n, kMinTermsPerThread, body);
    } else {
      body(size_t{0}, n);
    }
  }
};

double Solver::Cost(const State& x) const {
  std::vector<double>& term_cost = term_scratch_;
  term_cost.resize(p_.terms.size());
  const std::vector<Eigen::Matrix3d>& rotations = Rotations(x);
  Slices(p_.terms.size(), [&](size_t begin, size_t end) {
    Eigen::Vector2d r;
    for (size_t k = begin; k < end; ++k) {
      const StereoBaTerm& t = p_.terms[k];
      t.cost->EvaluateTangent(rotations[t.pose], x.poses[t.pose].data(), x.points[t.point].data(), r.data(),
                              nullptr, nullptr);
      double scale;
      Loss(r, &term_cost[k], &scale);
    }
  });
  double cost = 0.0;
  for (double c : term_cost) cost += c;  // in term order, as one thread would
  Vector6d fr;
  for (const StereoBaPoseFactor& f : p_.factors) {
    const double* params[2] = {x.poses[f.a].data(), x.poses[f.b].data()};
    f.cost->Evaluate(params, fr.data(), nullptr);
    cost += 0.5 * fr.squaredNorm();
  }
  return cost;
}

void Solver::Linearize() {
  Linearization& l = lin_;
  const size_t nt = p_.terms.size(), nq = p_.points.size();
  const int nf = s_.num_free;
  // The factors' tangent Jacobians: ambient x the manifold's 7x6 PlusJacobian, as Ceres.
  std::vector<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>> plus(p_.poses.size());
  for (size_t i = 0; i < p_.poses.size() && !p_.factors.empty(); ++i) {
    if (s_.free_slot[i] >= 0) manifold_.PlusJacobian(x_.poses[i].data(), plus[i].data());
  }
  l.cost = 0.0;
  l.r.resize(nt);
  l.j_pose.resize(nt);
  l.j_point.resize(nt);
  l.u.assign(nf, Matrix6d::Zero());
  l.g_pose.assign(nf, Vector6d::Zero());
  l.v.assign(nq, Eigen::Matrix3d::Zero());
  l.g_point.assign(nq, Eigen::Vector3d::Zero());
  l.w.assign(s_.w_slot.size(), Matrix63d::Zero());
  std::vector<double>& term_cost = term_scratch_;
  term_cost.resize(nt);
  const std::vector<Eigen::Matrix3d>& rotations = Rotations(x_);
  // Each term's loss-corrected residual and Jacobians, in parallel: a function of that term alone.
  Slices(nt, [&](size_t begin, size_t end) {
    Eigen::Matrix<double, 2, 6, Eigen::RowMajor> pose_jacobian;
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> point_jacobian;
    for (size_t k = begin; k < end; ++k) {
      const StereoBaTerm& t = p_.terms[k];
      const int slot = s_.free_slot[t.pose];
      Eigen::Vector2d r;
      // The tangent Jacobians directly (what Ceres gets as ambient x PlusJacobian).
      t.cost->EvaluateTangent(rotations[t.pose], x_.poses[t.pose].data(), x_.points[t.point].data(), r.data(),
                              slot >= 0 ? pose_jacobian.data() : nullptr, point_jacobian.data());
      double scale;
      Loss(r, &term_cost[k], &scale);
      l.r[k] = scale * r;
      l.j_point[k] = scale * point_jacobian;
      if (slot >= 0) {
        l.j_pose[k] = scale * pose_jacobian;
      } else {
        l.j_pose[k].setZero();
      }
    }
  });
  // The sums: each block over its own terms in ascending term order, as one pass in term order
  // adds them; the points' blocks (V, g, W) on the threads, then the free poses' (U, g).
  for (size_t k = 0; k < nt; ++k) l.cost += term_cost[k];
  Slices(nq, [&](size_t begin, size_t end) {
    for (size_t j = begin; j < end; ++j) {
      for (int i = s_.point_terms_begin[j]; i < s_.point_terms_begin[j + 1]; ++i) {
        const int k = s_.point_terms[i];
        if (s_.term_w[k] >= 0) l.w[s_.term_w[k]] += l.j_pose[k].transpose() * l.j_point[k];
        l.v[j] += l.j_point[k].transpose() * l.j_point[k];
        l.g_point[j] += l.j_point[k].transpose() * l.r[k];
      }
    }
  });
  for (int slot = 0; slot < nf; ++slot) {
    for (int i = s_.slot_terms_begin[slot]; i < s_.slot_terms_begin[slot + 1]; ++i) {
      const int k = s_.slot_terms[i];
      l.u[slot] += l.j_pose[k].transpose() * l.j_pose[k];
      l.g_pose[slot] += l.j_pose[k].transpose() * l.r[k];
    }
  }
  const size_t nfac = p_.factors.size();
  l.factor_r.resize(nfac);
  l.factor_ja.resize(nfac);
  l.factor_jb.resize(nfac);
  Eigen::Matrix<double, 6, 7, Eigen::RowMajor> amb_a, amb_b;
  for (size_t k = 0; k < nfac; ++k) {
    const StereoBaPoseFactor& f = p_.factors[k];
    const int sa = s_.free_slot[f.a], sb = s_.free_slot[f.b];
    const double* params[2] = {x_.poses[f.a].data(), x_.poses[f.b].data()};
    double* jacobians[2] = {sa >= 0 ? amb_a.data() : nullptr, sb >= 0 ? amb_b.data() : nullptr};
    f.cost->Evaluate(params, l.factor_r[k].data(), jacobians);
    l.cost += 0.5 * l.factor_r[k].squaredNorm();
    l.factor_ja[k] = sa >= 0 ? Matrix6d(amb_a * plus[f.a]) : Matrix6d::Zero();
    l.factor_jb[k] = sb >= 0 ? Matrix6d(amb_b * plus[f.b]) : Matrix6d::Zero();
    if (sa >= 0) {
      l.u[sa] += l.factor_ja[k].transpose() * l.factor_ja[k];
      l.g_pose[sa] += l.factor_ja[k].transpose() * l.factor_r[k];
    }
    if (sb >= 0) {
      l.u[sb] += l.factor_jb[k].transpose() * l.factor_jb[k];
      l.g_pose[sb] += l.factor_jb[k].transpose() * l.factor_r[k];
    }
  }
  // Ceres's LM diagonal: the Jacobian's squared column norms, clamped.
  l.d_pose.resize(nf);
  for (int i = 0; i < nf; ++i) l.d_pose[i] = l.u[i].diagonal().cwiseMax(kMinDiagonal).cwiseMin(kMaxDiagonal);
  l.d_point.resize(nq);
  for (size_t j = 0; j < nq; ++j) l.d_point[j] = l.v[j].diagonal().cwiseMax(kMinDiagonal).cwiseMin(kMaxDiagonal);
}

bool Solver::Step(double radius, std::vector<Vector6d>* d_pose, std::vector<Eigen::Vector3d>* d_point) const {
  const int nf = s_.num_free;
  Eigen::VectorXd rhs(6 * nf);
  Eigen::VectorXd pose_step;
  if (nf > 0 && s_.sparse_reduced) {
    SparseReduced reduced(nf, s_.off_blocks.size());
    Reduce(radius, &reduced, &rhs);
    const Eigen::SparseMatrix<double> lower = reduced.Lower(s_.off_blocks);
    if (!sparse_llt_) {
      sparse_llt_ = std::make_unique<SparseLlt>();
      sparse_llt_->analyzePattern(lower);  // every step's pattern: CHOLMOD's ordering and symbolic factor
    }
    sparse_llt_->factorize(lower);
    if (sparse_llt_->info() != Eigen::Success) return false;
    pose_step = sparse_llt_->solve(rhs);
  } else {
    DenseReduced reduced(nf);
    Reduce(radius, &reduced, &rhs);
    for (int i = 0; i < nf; ++i)
      for (int j = i + 1; j < nf; ++j)
        reduced.m.block<6, 6>(6 * i, 6 * j) = reduced.m.block<6, 6>(6 * j, 6 * i).transpose();
    if (nf > 0) {
      const Eigen::LLT<Eigen::MatrixXd> llt(reduced.m);
      if (llt.info() != Eigen::Success) return false;
      pose_step = llt.solve(rhs);
    }
  }
  if (nf > 0 && !pose_step.allFinite()) return false;
  d_pose->resize(nf);
  for (int i = 0; i < nf; ++i) (*d_pose)[i] = pose_step.segment<6>(6 * i);
  // Back-substitution: delta_point = V^-1 (-g_point - W^T delta_pose).
  const Linearization& l = lin_;
  const size_t nq = p_.points.size();
  d_point->assign(nq, Eigen::Vector3d::Zero());
  std::vector<char> finite(nq, 1);
  Slices(nq, [&](size_t begin, size_t end) {
    for (size_t j = begin; j < end; ++j) {
      if (!s_.point_active[j]) continue;
      Eigen::Vector3d b = -l.g_point[j];
      for (int a = s_.point_begin[j]; a < s_.point_begin[j + 1]; ++a)
        b -= l.w[a].transpose() * (*d_pose)[s_.w_slot[a]];
      (*d_point)[j] = v_inverse_[j] * b;
      finite[j] = (*d_point)[j].allFinite();
    }
  });
  return std::all_of(finite.begin(), finite.end(), [](char f) { return f != 0; });
}

template <typename Reduced>
void Solver::Reduce(double radius, Reduced* reduced, Eigen::VectorXd* rhs) const {
  const Linearization& l = lin_;
  const int nf = s_.num_free;
  const size_t nq = p_.points.size();
  for (int i = 0; i < nf; ++i) {
    reduced->Diagonal(i) = l.u[i];
    reduced->Diagonal(i).diagonal() += l.d_pose[i] / radius;
    rhs->segment<6>(6 * i) = -l.g_pose[i];
  }
  int coupled_factor = 0;  // the couplings in Structure's order: factor_block, then pair_block
  for (size_t k = 0; k < p_.factors.size(); ++k) {
    const int sa = s_.free_slot[p_.factors[k].a], sb = s_.free_slot[p_.factors[k].b];
    if (sa < 0 || sb < 0) continue;
    reduced->AddPair(sa, sb, s_.sparse_reduced ? s_.factor_block[coupled_factor++] : -1,
                     l.factor_ja[k].transpose() * l.factor_jb[k]);
  }
  // Eliminate each point: S -= W V^-1 W^T, rhs -= W V^-1 (-g_point) (Eq. 3.21). Each point's
  // V^-1 and W V^-1 first (a function of that point alone, on the threads), then the sums
  // into the reduced system serially in point order.
  std::vector<Eigen::Matrix3d>& v_inverse = v_inverse_;
  std::vector<Matrix63d>& wv = wv_;
  v_inverse.resize(nq);  // an inactive point's entries are neither written nor read
  wv.resize(s_.w_slot.size());
  Slices(nq, [&](size_t begin, size_t end) {
    for (size_t j = begin; j < end; ++j) {
      if (!s_.point_active[j]) continue;
      Eigen::Matrix3d damped = l.v[j];
      damped.diagonal() += l.d_point[j] / radius;
      v_inverse[j] = damped.inverse();
      for (int a = s_.point_begin[j]; a < s_.point_begin[j + 1]; ++a) wv[a] = l.w[a] * v_inverse[j];
    }
  });
  int pair = 0;
  for (size_t j = 0; j < nq; ++j) {
    if (!s_.point_active[j]) continue;
    const int begin = s_.point_begin[j], end = s_.point_begin[j + 1];
    for (int a = begin; a < end; ++a) rhs->segment<6>(6 * s_.w_slot[a]) += wv[a] * l.g_point[j];
    for (int a = begin; a < end; ++a) {
      const int sa = s_.w_slot[a];
      reduced->Diagonal(sa) -= wv[a] * l.w[a].transpose();
      for (int b = a + 1; b < end; ++b)
        reduced->AddPair(sa, s_.w_slot[b], s_.sparse_reduced ? s_.pair_block[pair++] : -1,
                         -(wv[a] * l.w[b].transpose()));
    }
  }
}

double Solver::ModelCostChange(const std::vector<Vector6d>& d_pose,
                               const std::vector<Eigen::Vector3d>& d_point) const {
  // Ceres: -(J step)^T (r + J step / 2).
  std::vector<double>& term_change = term_scratch_;
  term_change.resize(p_.terms.size());
  Slices(p_.terms.size(), [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      const StereoBaTerm& t = p_.terms[k];
      const int slot = s_.free_slot[t.pose];
      Eigen::Vector2d m = lin_.j_point[k] * d_point[t.point];
      if (slot >= 0) m += lin_.j_pose[k] * d_pose[slot];
      term_change[k] = m.dot(lin_.r[k] + 0.5 * m);
    }
  });
  double change = 0.0;
  for (double c : term_change) change -= c;  // in term order
  for (size_t k = 0; k < p_.factors.size(); ++k) {
    const int sa = s_.free_slot[p_.factors[k].a], sb = s_.free_slot[p_.factors[k].b];
    Vector6d m = Vector6d::Zero();
    if (sa >= 0) m += lin_.factor_ja[k] * d_pose[sa];
    if (sb >= 0) m += lin_.factor_jb[k] * d_pose[sb];
    change -= m.dot(lin_.factor_r[k] + 0.5 * m);
  }
  return change;
}

State Solver::Plus(const State& x, const std::vector<Vector6d>& d_pose,
                   const std::vector<Eigen::Vector3d>& d_point) const {
  State y = x;
  for (size_t i = 0; i < x.poses.size(); ++i) {
    const int slot = s_.free_slot[i];
    if (slot >= 0) manifold_.Plus(x.poses[i].data(), d_pose[slot].data(), y.poses[i].data());
  }
  for (size_t j = 0; j < x.points.size(); ++j) y.points[j] = x.points[j] + d_point[j];
  return y;
}

double Solver::GradientMaxNorm() const {
  // Ceres: max |x - Plus(x, -g)| over the program's parameters.
  double norm = 0.0;
  for (size_t i = 0; i < p_.poses.size(); ++i) {
    const int slot = s_.free_slot[i];
    if (slot < 0 || !s_.pose_active[i]) continue;
    const Vector6d minus_g = -lin_.g_pose[slot];
    std::array<double, 7> moved;
    manifold_.Plus(x_.poses[i].data(), minus_g.data(), moved.data());
    for (int c = 0; c < 7; ++c) norm = std::max(norm, std::abs(x_.poses[i][c] - moved[c]));
  }
  for (size_t j = 0; j < p_.points.size(); ++j) {
    if (s_.point_active[j]) norm = std::max(norm, lin_.g_point[j].cwiseAbs().maxCoeff());
  }
  return norm;
}

void Solver::Norms(const State& y, double* x_norm, double* step_norm) const {
  double xx = 0.0, dd = 0.0;
  for (size_t i = 0; i < p_.poses.size(); ++i) {
    if (s_.free_slot[i] < 0 || !s_.pose_active[i]) continue;
    for (int c = 0; c < 7; ++c) {
      xx += x_.poses[i][c] * x_.poses[i][c];
      const double d = x_.poses[i][c] - y.poses[i][c];
      dd += d * d;
    }
  }
  for (size_t j = 0; j < p_.points.size(); ++j) {
    if (!s_.point_active[j]) continue;
    xx += x_.points[j].squaredNorm();
    dd += (x_.points[j] - y.points[j]).squaredNorm();
  }
  *x_norm = std::sqrt(xx);
  *step_norm = std::sqrt(dd);
}

StereoBaSolverSummary Solver::Run() {
  StereoBaSolverSummary summary;
  Linearize();
  summary.initial_cost = summary.final_cost = lin_.cost;
  summary.iterations = 1;  // Ceres's iteration 0
  if (!std::isfinite(lin_.cost)) return summary;
  summary.usable = true;
  if (GradientMaxNorm() <= o_.gradient_tolerance) return summary;
  double radius = o_.initial_trust_region_radius, decrease_factor = 2.0;
  int invalid_steps = 0;
  std::vector<Vector6d> d_pose;
  std::vector<Eigen::Vector3d> d_point;
  for (int iteration = 1; iteration <= o_.max_iterations; ++iteration) {
    double model_change = 0.0;
    const bool valid = Step(radius, &d_pose, &d_point) && (model_change = ModelCostChange(d_pose, d_point)) > 0.0;
    if (!valid) {
      if (++invalid_steps > kMaxConsecutiveInvalidSteps) {
        summary.usable = false;
        break;
      }
      radius /= decrease_factor;
      decrease_factor *= 2.0;
      ++summary.iterations;
      if (radius < kMinRadius) break;
      continue;
    }
    invalid_steps = 0;
    const State candidate = Plus(x_, d_pose, d_point);
    double candidate_cost = Cost(candidate);
    if (!std::isfinite(candidate_cost)) candidate_cost = std::numeric_limits<double>::max();
    double x_norm, step_norm;
    Norms(candidate, &x_norm, &step_norm);
    // Converged: Ceres returns without taking this last step.
    if (step_norm <= o_.parameter_tolerance * (x_norm + o_.parameter_tolerance)) break;
    if (std::abs(lin_.cost - candidate_cost) <= o_.function_tolerance * lin_.cost) break;
    ++summary.iterations;
    const double relative_decrease = (lin_.cost - candidate_cost) / model_change;
    if (relative_decrease > kMinRelativeDecrease) {
      x_ = candidate;
      Linearize();
      ++summary.successful_steps;
      radius = std::min(kMaxRadius, radius / std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * relative_decrease - 1.0, 3)));
      decrease_factor = 2.0;
      if (GradientMaxNorm() <= o_.gradient_tolerance) break;
    } else {
      radius /= decrease_factor;
      decrease_factor *= 2.0;
    }
    if (radius < kMinRadius) break;
  }
  summary.final_cost = lin_.cost;
  WriteBack();
  return summary;
}

}  // namespace

StereoBaSolverSummary SolveStereoBa(const StereoBaProblem& problem, const StereoBaSolverOptions& options) {
  return Solver(problem, options).Run();
}

}  // namespace vismap::frontend
