#include "tools/reach/Solver.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "tools/reach/BoundaryConditions.hpp"
#include "tools/reach/SlabPool.hpp"
#include "tools/reach/StageKernel.hpp"
#include "tools/reach/TimeIntegration.hpp"

namespace qrecover::reach {
namespace {

constexpr std::size_t kStencil = 2 * kGhost + 1;

// Rows are processed in runs of a multiple of kLanes nodes, so the vectorized loops never fall
// into a scalar remainder (the last dimension is often 40-60 nodes long). The extra lanes read
// the padding after the value arrays or the next row and are thrown away.
constexpr std::size_t kLanes = 8;
std::size_t padded(std::size_t n) {
  return (n + kLanes - 1) / kLanes * kLanes;
}

// Per-thread work space for one row: sized once per solve, never reallocated.
template <class Real>
struct Scratch {
  Scratch(std::size_t dims, std::size_t n)
      : line(n + 2 * kGhost + kLanes),
        ghostRows(kStencil * n),
        left(dims * n),
        right(dims * n),
        centre(dims * n),
        hamiltonian(n),
        alpha(dims * n),
        rate(n) {}
  std::vector<Real> line;
  std::vector<Real> ghostRows;
  std::vector<Real> left;
  std::vector<Real> right;
  std::vector<Real> centre;
  std::vector<Real> hamiltonian;
  std::vector<Real> alpha;
  std::vector<Real> rate;
};

template <class Real>
class Engine {
 public:
  Engine(const Problem<Real>& problem, const SolverOptions& options)
      : grid_(*problem.grid),
        dynamics_(*problem.dynamics),
        problem_(problem),
        options_(options),
        dims_(grid_.dims()),
        rowDim_(dims_ - 1),
        rowLength_(grid_.nodes(rowDim_)),
        runLength_(padded(rowLength_)),
        slabs_(dims_ == 1 ? 1 : grid_.nodes(0)),
        rowsPerSlab_(dims_ == 1 ? 1 : grid_.totalNodes() / (grid_.nodes(0) * rowLength_)),
        pool_(options.threads),
        rowCoordinate_(rowLength_),
        slabMax_(slabs_) {
    for (std::size_t j = 0; j < rowLength_; ++j) {
      rowCoordinate_[j] = static_cast<Real>(grid_.coordinate(rowDim_, j));
    }
    for (std::size_t d = 0; d < dims_; ++d) {
      invDx_[d] = static_cast<Real>(1.0 / grid_.dx(d));
    }
    for (std::size_t w = 0; w < pool_.threads(); ++w) {
      scratch_.emplace_back(dims_, runLength_);
    }
  }

  Solution<Real> run();

 private:
  // The outer indices (dims 0..dims-2) and flat offset of row r of slab s.
  std::size_t rowStart(std::size_t slab, std::size_t row,
                       std::array<std::size_t, kMaxDims>& index) const {
    index = {};
    if (dims_ == 1) {
      return 0;
    }
    index[0] = slab;
    for (std::size_t d = rowDim_; d-- > 1;) {
      index[d] = row % grid_.nodes(d);
      row /= grid_.nodes(d);
    }
    std::size_t base = 0;
    for (std::size_t d = 0; d < rowDim_; ++d) {
      base += index[d] * grid_.stride(d);
    }
    return base;
  }

  RowView<Real> rowView(const std::array<std::size_t, kMaxDims>& index) const {
    RowView<Real> view;
    view.length = rowLength_;
    view.rowCoordinate = rowCoordinate_.data();
    view.roles = problem_.roles;
    for (std::size_t d = 0; d < rowDim_; ++d) {
      view.outerIndex[d] = index[d];
      view.outerCoordinate[d] = static_cast<Real>(grid_.coordinate(d, index[d]));
    }
    return view;
  }

  void setUpStep();
  void derivativesAlongRow(const Real* u, std::size_t base, Scratch<Real>& s, Real* left,
                           Real* right, Real* centre) const;
  void derivativesAcross(const Real* u, std::size_t base, std::size_t d, std::size_t i,
                         Scratch<Real>& s, Real* left, Real* right, Real* centre) const;
  void rowDerivatives(const Real* u, std::size_t base,
                      const std::array<std::size_t, kMaxDims>& index, Scratch<Real>& s,
                      RowView<Real>& view) const;
  void stage(const Real* u0, const Real* in, Real* out, Real dt, RungeKuttaStage coefficients,
             bool last);
  void step(double dt);

  const Grid& grid_;
  Dynamics<Real>& dynamics_;
  const Problem<Real>& problem_;
  const SolverOptions& options_;
  std::size_t dims_;
  std::size_t rowDim_;
  std::size_t rowLength_;
  std::size_t runLength_;  // rowLength_ rounded up to kLanes
  std::size_t slabs_;
  std::size_t rowsPerSlab_;
  SlabPool pool_;
  std::vector<Real> rowCoordinate_;
  std::vector<Scratch<Real>> scratch_;
  std::vector<Real> slabMax_;
  std::array<Real, kMaxDims> invDx_{};
  std::array<Real, kMaxDims> alphaMax_{};
  std::vector<Real> globalAlpha_;  // alphaMax_[d] repeated over a run, per dimension
  double cflStep_ = 0.0;
  std::vector<Real> v0_, a_, b_;
  double maxChange_ = 0.0;
};

// The CFL step: dt = CFL / max_x sum_i alpha_i(x)/dx_i (local) or CFL / sum_i alphaMax_i/dx_i
// (global). The dynamics are time-invariant, so it is computed once.
template <class Real>
void Engine<Real>::setUpStep() {
  std::vector<std::array<Real, kMaxDims>> slabAlpha(slabs_);
  std::vector<Real> slabBound(slabs_);
  pool_.run(slabs_, [&](std::size_t slab, std::size_t worker) {
    Scratch<Real>& s = scratch_[worker];
    std::array<Real, kMaxDims> amax{};
    Real bound = Real(0);
    std::vector<Real>& sum = s.rate;
    for (std::size_t r = 0; r < rowsPerSlab_; ++r) {
      std::array<std::size_t, kMaxDims> index;
      rowStart(slab, r, index);
      const RowView<Real> view = rowView(index);
      std::fill(sum.begin(), sum.end(), Real(0));
      for (std::size_t d = 0; d < dims_; ++d) {
        dynamics_.alphaRow(view, d, s.alpha.data());
        for (std::size_t j = 0; j < rowLength_; ++j) {
          amax[d] = std::max(amax[d], s.alpha[j]);
          sum[j] += s.alpha[j] * invDx_[d];
        }
      }
      for (std::size_t j = 0; j < rowLength_; ++j) {
        bound = std::max(bound, sum[j]);
      }
    }
    slabAlpha[slab] = amax;
    slabBound[slab] = bound;
  });
  Real localBound = Real(0);
  for (std::size_t slab = 0; slab < slabs_; ++slab) {
    localBound = std::max(localBound, slabBound[slab]);
    for (std::size_t d = 0; d < dims_; ++d) {
      alphaMax_[d] = std::max(alphaMax_[d], slabAlpha[slab][d]);
    }
  }
  double inverse = 0.0;
  if (options_.dissipation == Dissipation::kGlobal) {
    for (std::size_t d = 0; d < dims_; ++d) {
      inverse += static_cast<double>(alphaMax_[d]) / grid_.dx(d);
    }
  } else {
    inverse = static_cast<double>(localBound);
  }
  cflStep_ = inverse > 0.0 ? options_.cfl / inverse : problem_.horizon_s;
  globalAlpha_.assign(dims_ * runLength_, Real(0));
  for (std::size_t d = 0; d < dims_; ++d) {
    std::fill_n(globalAlpha_.begin() + static_cast<std::ptrdiff_t>(d * runLength_), runLength_,
                alphaMax_[d]);
  }
}

template <class Real>
void Engine<Real>::derivativesAlongRow(const Real* u, std::size_t base, Scratch<Real>& s,
                                       Real* left, Real* right, Real* centre) const {
  const std::size_t n = rowLength_;
  Real* line = s.line.data();
  std::copy(u + base, u + base + n, line + kGhost);
  for (std::size_t k = 1; k <= kGhost; ++k) {
    if (grid_.periodic(rowDim_)) {
      // A periodic dimension has at least 3 nodes, so k <= 3 wraps at most once.
      line[kGhost - k] =
          line[kGhost + (k <= n ? n - k : wrapIndex(0, -static_cast<std::ptrdiff_t>(k), n))];
      line[kGhost + n - 1 + k] =
          line[kGhost + (k <= n ? k - 1 : wrapIndex(n - 1, static_cast<std::ptrdiff_t>(k), n))];
    } else {
      extrapolateAwayFromZero(line + kGhost, line + kGhost + 1, k, 1, line + kGhost - k);
      extrapolateAwayFromZero(line + kGhost + n - 1, line + kGhost + n - 2, k, 1,
                              line + kGhost + n - 1 + k);
    }
  }
  StencilRows<Real> v;
  for (std::size_t k = 0; k < kStencil; ++k) {
    v[k] = line + k;
  }
  upwindDerivatives(options_.scheme, v, runLength_, invDx_[rowDim_], left, right, centre);
}

template <class Real>
void Engine<Real>::derivativesAcross(const Real* u, std::size_t base, std::size_t d, std::size_t i,
                                     Scratch<Real>& s, Real* left, Real* right,
                                     Real* centre) const {
  const std::size_t n = runLength_;
  const std::size_t nodes = grid_.nodes(d);
  const std::size_t stride = grid_.stride(d);
  const Real* row0 = u + base - i * stride;  // index 0 of dimension d
  StencilRows<Real> v;
  for (std::size_t k = 0; k < kStencil; ++k) {
    const auto offset = static_cast<std::ptrdiff_t>(k) - static_cast<std::ptrdiff_t>(kGhost);
    const std::ptrdiff_t target = static_cast<std::ptrdiff_t>(i) + offset;
    if (target >= 0 && target < static_cast<std::ptrdiff_t>(nodes)) {
      v[k] = row0 + static_cast<std::size_t>(target) * stride;
    } else if (grid_.periodic(d)) {
      v[k] = row0 + wrapIndex(i, offset, nodes) * stride;
    } else {
      Real* ghost = s.ghostRows.data() + k * n;
      if (target < 0) {
        extrapolateAwayFromZero(row0, row0 + stride, static_cast<std::size_t>(-target), n, ghost);
      } else {
        const Real* edge = row0 + (nodes - 1) * stride;
        extrapolateAwayFromZero(edge, edge - stride, static_cast<std::size_t>(target) - (nodes - 1),
                                n, ghost);
      }
      v[k] = ghost;
    }
  }
  upwindDerivatives(options_.scheme, v, runLength_, invDx_[d], left, right, centre);
}

// The upwind derivatives of one row in every dimension, their means into the view.
template <class Real>
void Engine<Real>::rowDerivatives(const Real* u, std::size_t base,
                                  const std::array<std::size_t, kMaxDims>& index, Scratch<Real>& s,
                                  RowView<Real>& view) const {
  const std::size_t n = runLength_;
  for (std::size_t d = 0; d < dims_; ++d) {
    Real* left = s.left.data() + d * n;
    Real* right = s.right.data() + d * n;
    Real* centre = s.centre.data() + d * n;
    if (d == rowDim_) {
      derivativesAlongRow(u, base, s, left, right, centre);
    } else {
      derivativesAcross(u, base, d, index[d], s, left, right, centre);
    }
    view.p[d] = centre;
  }
}

template <class Real>
void Engine<Real>::stage(const Real* u0, const Real* in, Real* out, Real dt,
                         RungeKuttaStage coefficients, bool last) {
  const bool global = options_.dissipation == Dissipation::kGlobal;
  // The largest change of a step, for the convergence stop only.
  const bool trackChange = last && options_.convergenceRate > 0.0;
  pool_.run(slabs_, [&](std::size_t slab, std::size_t worker) {
    Scratch<Real>& s = scratch_[worker];
    const std::size_t n = runLength_;
    StageRow<Real> row;
    row.length = rowLength_;
    row.runLength = n;
    row.dims = dims_;
    row.hamiltonian = s.hamiltonian.data();
    row.rate = s.rate.data();
    row.previousWeight = static_cast<Real>(coefficients.previousWeight);
    row.eulerWeight = static_cast<Real>(coefficients.eulerWeight);
    row.dt = dt;
    row.tube = last && problem_.kind == SetKind::kReachableTube;
    for (std::size_t d = 0; d < dims_; ++d) {
      row.left[d] = s.left.data() + d * n;
      row.right[d] = s.right.data() + d * n;
      row.alpha[d] = global ? globalAlpha_.data() + d * n : s.alpha.data() + d * n;
    }
    Real change = Real(0);
    for (std::size_t r = 0; r < rowsPerSlab_; ++r) {
      std::array<std::size_t, kMaxDims> index;
      const std::size_t base = rowStart(slab, r, index);
      RowView<Real> view = rowView(index);
      rowDerivatives(in, base, index, s, view);
      dynamics_.hamiltonianRow(view, s.hamiltonian.data());
      if (!global) {
        for (std::size_t d = 0; d < dims_; ++d) {
          dynamics_.alphaRow(view, d, s.alpha.data() + d * n);
        }
      }
      row.x0 = u0 + base;
      row.x = in + base;
      row.y = out + base;
      row.obstacle = last && !problem_.obstacle.empty() ? problem_.obstacle.data() + base : nullptr;
      laxFriedrichsStage(row);
      if (trackChange) {
        for (std::size_t j = 0; j < rowLength_; ++j) {
          const Real d = std::abs(row.y[j] - row.x0[j]);
          change = change > d ? change : d;
        }
      }
    }
    slabMax_[slab] = change;
  });
  if (last) {
    Real change = Real(0);
    for (const Real m : slabMax_) {
      change = std::max(change, m);
    }
    maxChange_ = static_cast<double>(change);
  }
}

template <class Real>
void Engine<Real>::step(double dt) {
  const TvdRungeKutta rk = tvdRungeKutta(options_.rungeKuttaOrder);
  const auto h = static_cast<Real>(dt);
  const Real* in = v0_.data();
  for (std::size_t k = 0; k < rk.stages; ++k) {
    const bool last = k + 1 == rk.stages;
    Real* out = (k % 2 == 0) ? a_.data() : b_.data();
    stage(v0_.data(), in, out, h, rk.stage[k], last);
    in = out;
  }
  // The new value is where the last stage wrote it.
  if (rk.stages % 2 == 1) {
    std::swap(v0_, a_);
  } else {
    std::swap(v0_, b_);
  }
}

template <class Real>
Solution<Real> Engine<Real>::run() {
  setUpStep();
  // Padding after the last row for the runs that read past it (kLanes).
  v0_.assign(problem_.target.size() + runLength_, Real(0));
  std::copy(problem_.target.begin(), problem_.target.end(), v0_.begin());
  if (!problem_.obstacle.empty()) {
    for (std::size_t n = 0; n < problem_.obstacle.size(); ++n) {
      v0_[n] = std::max(v0_[n], -problem_.obstacle[n]);
    }
  }
  a_.assign(v0_.size(), Real(0));
  if (options_.rungeKuttaOrder > 1) {
    b_.assign(v0_.size(), Real(0));
  }

  Solution<Real> solution;
  solution.cflStep_s = cflStep_;
  for (std::size_t d = 0; d < dims_; ++d) {
    solution.alphaMax[d] = static_cast<double>(alphaMax_[d]);
  }
  std::vector<double> stops;
  for (const double t : options_.snapshotTimes) {
    if (t > 0.0 && t < problem_.horizon_s) {
      stops.push_back(t);
    }
  }
  stops.push_back(problem_.horizon_s);
  const bool snapshotAtHorizon =
      std::find(options_.snapshotTimes.begin(), options_.snapshotTimes.end(), problem_.horizon_s) !=
      options_.snapshotTimes.end();

  double t = 0.0;
  std::size_t next = 0;
  while (next < stops.size()) {
    const double stop = stops[next];
    double dt = cflStep_;
    bool lands = false;
    // Within a millionth of a step of the stop: take the remainder instead of a sliver later.
    if (t + dt * (1.0 + 1e-6) >= stop) {
      dt = stop - t;
      lands = true;
    }
    step(dt);
    ++solution.steps;
    t = lands ? stop : t + dt;
    if (lands) {
      const bool isHorizon = next + 1 == stops.size();
      if (!isHorizon || snapshotAtHorizon) {
        solution.snapshotTimes.push_back(t);
        solution.snapshots.emplace_back(
            v0_.begin(), v0_.begin() + static_cast<std::ptrdiff_t>(v0_.size() - runLength_));
      }
      ++next;
    }
    if (options_.convergenceRate > 0.0 && maxChange_ / dt <= options_.convergenceRate) {
      solution.converged = true;
      break;
    }
  }
  solution.time_s = t;
  v0_.resize(grid_.totalNodes());
  solution.value = std::move(v0_);
  return solution;
}

void validate(const Grid& grid, std::size_t targetSize, std::size_t obstacleSize,
              std::size_t stateDims, double horizon, const SolverOptions& options) {
  if (targetSize != grid.totalNodes()) {
    throw std::invalid_argument("solver: the target has " + std::to_string(targetSize) +
                                " values for " + std::to_string(grid.totalNodes()) + " nodes");
  }
  if (obstacleSize != 0 && obstacleSize != grid.totalNodes()) {
    throw std::invalid_argument("solver: the obstacle does not match the grid");
  }
  if (stateDims != grid.dims()) {
    throw std::invalid_argument("solver: the dynamics have " + std::to_string(stateDims) +
                                " states, the grid " + std::to_string(grid.dims()) + " dimensions");
  }
  if (!(horizon > 0.0) || !std::isfinite(horizon)) {
    throw std::invalid_argument("solver: the horizon must be positive");
  }
  if (!(options.cfl > 0.0 && options.cfl <= 1.0)) {
    throw std::invalid_argument("solver: CFL number in (0, 1]");
  }
  if (options.threads == 0) {
    throw std::invalid_argument("solver: at least one thread");
  }
  static_cast<void>(tvdRungeKutta(options.rungeKuttaOrder));
}

}  // namespace

template <class Real>
std::size_t memoryEstimateBytes(const Grid& grid, const SolverOptions& options, bool obstacle) {
  const std::size_t n = grid.totalNodes();
  const std::size_t row = grid.nodes(grid.dims() - 1);
  const std::size_t valueArrays = std::size_t{3} /*target, V, stage*/ +
                                  (options.rungeKuttaOrder > 1 ? 1U : 0U) + (obstacle ? 1U : 0U) +
                                  options.snapshotTimes.size();
  const std::size_t perThread =
      (row + 2 * kGhost + kStencil * row + 3 * grid.dims() * row + 3 * row) * sizeof(Real);
  return valueArrays * n * sizeof(Real) + options.threads * perThread;
}

template <class Real>
Solution<Real> solve(const Problem<Real>& problem, const SolverOptions& options) {
  if (problem.grid == nullptr || problem.dynamics == nullptr) {
    throw std::invalid_argument("solver: a problem needs a grid and dynamics");
  }
  validate(*problem.grid, problem.target.size(), problem.obstacle.size(),
           problem.dynamics->stateDims(), problem.horizon_s, options);
  problem.dynamics->bind(*problem.grid);
  Engine<Real> engine(problem, options);
  return engine.run();
}

template std::size_t memoryEstimateBytes<float>(const Grid&, const SolverOptions&, bool);
template std::size_t memoryEstimateBytes<double>(const Grid&, const SolverOptions&, bool);
template Solution<float> solve<float>(const Problem<float>&, const SolverOptions&);
template Solution<double> solve<double>(const Problem<double>&, const SolverOptions&);

}  // namespace qrecover::reach
