#pragma once
// The dynamics interface the solver sees, and the base class that turns a control- and
// disturbance-affine system x' = f0(x) + G(x) u + E(x) d into it, so a new system is one small
// file giving f0, G, E and its input sets (hj_reachability dynamics.py and systems/).
//
// The solver calls the dynamics once per row of nodes (the grid's contiguous last dimension),
// not once per node: the row loops below are templates over the concrete system, so its
// f0/G/E inline into them and the loop vectorizes, and the one virtual call is amortised over
// the row.
#include <array>
#include <cstddef>
#include <span>
#include <stdexcept>

#include "tools/reach/Grid.hpp"

namespace qrecover::reach {

/// What an input does with the Hamiltonian p . f.
enum class Sense { kMinimize, kMaximize };

/// The roles of control and disturbance in one problem.
struct Roles {
  Sense control = Sense::kMinimize;
  Sense disturbance = Sense::kMaximize;
  /// Capture / reach: the control drives into the target, the disturbance resists.
  static constexpr Roles capture() { return {Sense::kMinimize, Sense::kMaximize}; }
  /// Avoid: the control keeps out of the target (the unsafe set), the disturbance pushes in.
  static constexpr Roles avoid() { return {Sense::kMaximize, Sense::kMinimize}; }
};

/// n nodes along the grid's last dimension, all other indices fixed.
template <class Real>
struct RowView {
  std::size_t length = 0;
  /// Coordinates and indices of the fixed dimensions (0 .. dims-2).
  std::array<Real, kMaxDims> outerCoordinate{};
  std::array<std::size_t, kMaxDims> outerIndex{};
  /// Coordinates of the row's nodes along the last dimension [length].
  const Real* rowCoordinate = nullptr;
  /// Gradient components per dimension [length each]; unused by alphaRow.
  std::array<const Real*, kMaxDims> p{};
  Roles roles{};
};

template <class Real>
class Dynamics {
 public:
  virtual ~Dynamics() = default;

  [[nodiscard]] virtual std::size_t stateDims() const = 0;
  [[nodiscard]] virtual std::size_t controlDims() const = 0;
  [[nodiscard]] virtual std::size_t disturbanceDims() const = 0;

  /// x' = f(x, u, d).
  virtual void f(std::span<const Real> x, std::span<const Real> u, std::span<const Real> d,
                 std::span<Real> xdot) const = 0;
  /// The control optimal for gradient p under the roles (e.g. argmin_u p . f for capture).
  virtual void optimalControl(std::span<const Real> x, std::span<const Real> p, Roles roles,
                              std::span<Real> u) const = 0;
  /// The disturbance optimal for gradient p under the roles.
  virtual void optimalDisturbance(std::span<const Real> x, std::span<const Real> p, Roles roles,
                                  std::span<Real> d) const = 0;

  /// Called once before a solve on `grid`: a system may tabulate per-node terms (e.g. cos of
  /// an angle dimension) here. The default does nothing.
  virtual void bind(const Grid& grid) { static_cast<void>(grid); }
  /// H(x, p) = opt_u opt_d p . f(x, u, d) for every node of the row.
  virtual void hamiltonianRow(const RowView<Real>& row, Real* hamiltonian) const = 0;
  /// alpha_dim(x) >= |dH/dp_dim| for every p: max over u, d of |f_dim(x, u, d)|, the
  /// Lax-Friedrichs dissipation coefficient, for every node of the row.
  virtual void alphaRow(const RowView<Real>& row, std::size_t dim, Real* alpha) const = 0;
};

/// The state of one node as a system's f0/G/E see it: coordinates and grid indices (the
/// indices let a system read tables it built in bind()).
template <class Real, std::size_t N>
struct NodeState {
  std::array<Real, N> x{};
  std::array<std::size_t, N> index{};
};

/// Base of a system x' = f0(x) + G(x) u + E(x) d with u in a ControlSet, d in a
/// DisturbanceSet (Box or Ball of Sets.hpp). Derived provides, all inline and branch-free:
///   std::array<Real, N> drift(const std::array<Real, N>& x) const;          // f0
///   std::array<std::array<Real, M>, N> controlGain(const std::array<Real, N>& x) const;  // G
///   std::array<std::array<Real, K>, N> disturbanceGain(const std::array<Real, N>& x) const;
/// and optionally driftAt / controlGainAt / disturbanceGainAt taking a NodeState (table reads
/// on the grid instead of computing, e.g. trigonometry); they default to the above.
template <class Derived, class Real, std::size_t N, std::size_t M, std::size_t K, class ControlSet,
          class DisturbanceSet>
class ControlAndDisturbanceAffine : public Dynamics<Real> {
 public:
  using State = std::array<Real, N>;
  using Control = std::array<Real, M>;
  using Disturbance = std::array<Real, K>;
  using Node = NodeState<Real, N>;

  ControlAndDisturbanceAffine(ControlSet controlSet, DisturbanceSet disturbanceSet)
      : controlSet_(controlSet), disturbanceSet_(disturbanceSet) {}

  [[nodiscard]] std::size_t stateDims() const override { return N; }
  [[nodiscard]] std::size_t controlDims() const override { return M; }
  [[nodiscard]] std::size_t disturbanceDims() const override { return K; }
  [[nodiscard]] const ControlSet& controlSet() const { return controlSet_; }
  [[nodiscard]] const DisturbanceSet& disturbanceSet() const { return disturbanceSet_; }

  void f(std::span<const Real> x, std::span<const Real> u, std::span<const Real> d,
         std::span<Real> xdot) const override {
    if (u.size() < M || d.size() < K || xdot.size() < N) {
      throw std::invalid_argument("dynamics: an input or output has too few components");
    }
    const State s = toState(x);
    const State f0 = self().drift(s);
    const auto g = self().controlGain(s);
    const auto e = self().disturbanceGain(s);
    for (std::size_t i = 0; i < N; ++i) {
      Real v = f0[i];
      for (std::size_t k = 0; k < M; ++k) {
        v += g[i][k] * u[k];
      }
      for (std::size_t k = 0; k < K; ++k) {
        v += e[i][k] * d[k];
      }
      xdot[i] = v;
    }
  }

  void optimalControl(std::span<const Real> x, std::span<const Real> p, Roles roles,
                      std::span<Real> u) const override {
    if (u.size() < M) {
      throw std::invalid_argument("dynamics: the control has too few components");
    }
    const State s = toState(x);
    const Control c = transposeTimes<M>(self().controlGain(s), toState(p));
    const Control best = controlSet_.argmax(signed_(c, roles.control));
    for (std::size_t k = 0; k < M; ++k) {
      u[k] = best[k];
    }
  }

  void optimalDisturbance(std::span<const Real> x, std::span<const Real> p, Roles roles,
                          std::span<Real> d) const override {
    if (d.size() < K) {
      throw std::invalid_argument("dynamics: the disturbance has too few components");
    }
    const State s = toState(x);
    const Disturbance c = transposeTimes<K>(self().disturbanceGain(s), toState(p));
    const Disturbance best = disturbanceSet_.argmax(signed_(c, roles.disturbance));
    for (std::size_t k = 0; k < K; ++k) {
      d[k] = best[k];
    }
  }

  /// H at one node: p . f0 + opt_u p . G u + opt_d p . E d, with opt_s c . s = sign h(sign c)
  /// (sign +1 for a maximiser, -1 for a minimiser; h the set's support function).
  [[nodiscard]] Real hamiltonianAt(const Node& node, const State& p, Real controlSign,
                                   Real disturbanceSign) const {
    const State f0 = driftOf(node);
    Real h = Real(0);
    for (std::size_t i = 0; i < N; ++i) {
      h += p[i] * f0[i];
    }
    Control c = transposeTimes<M>(controlGainOf(node), p);
    for (std::size_t k = 0; k < M; ++k) {
      c[k] *= controlSign;
    }
    Disturbance e = transposeTimes<K>(disturbanceGainOf(node), p);
    for (std::size_t k = 0; k < K; ++k) {
      e[k] *= disturbanceSign;
    }
    return h + controlSign * controlSet_.support(c) + disturbanceSign * disturbanceSet_.support(e);
  }

  /// alpha_i at one node: |f0_i| + max_u |G_i u| + max_d |E_i d|.
  [[nodiscard]] Real alphaAt(const Node& node, std::size_t dim) const {
    const State f0 = driftOf(node);
    const auto g = controlGainOf(node);
    const auto e = disturbanceGainOf(node);
    const Real a = f0[dim] < Real(0) ? -f0[dim] : f0[dim];
    return a + controlSet_.maxMagnitude(g[dim]) + disturbanceSet_.maxMagnitude(e[dim]);
  }

  void hamiltonianRow(const RowView<Real>& row, Real* __restrict out) const override {
    const Real cs = row.roles.control == Sense::kMaximize ? Real(1) : Real(-1);
    const Real ds = row.roles.disturbance == Sense::kMaximize ? Real(1) : Real(-1);
    Node node = outerNode(row);
    for (std::size_t j = 0; j < row.length; ++j) {
      node.x[N - 1] = row.rowCoordinate[j];
      node.index[N - 1] = j;
      State p;
      for (std::size_t i = 0; i < N; ++i) {
        p[i] = row.p[i][j];
      }
      out[j] = hamiltonianAt(node, p, cs, ds);
    }
  }

  void alphaRow(const RowView<Real>& row, std::size_t dim, Real* __restrict out) const override {
    Node node = outerNode(row);
    for (std::size_t j = 0; j < row.length; ++j) {
      node.x[N - 1] = row.rowCoordinate[j];
      node.index[N - 1] = j;
      out[j] = alphaAt(node, dim);
    }
  }

 private:
  const Derived& self() const { return static_cast<const Derived&>(*this); }

  static State toState(std::span<const Real> x) {
    if (x.size() < N) {
      throw std::invalid_argument("dynamics: state has too few components");
    }
    State s;
    for (std::size_t i = 0; i < N; ++i) {
      s[i] = x[i];
    }
    return s;
  }

  static Node outerNode(const RowView<Real>& row) {
    Node node;
    for (std::size_t i = 0; i + 1 < N; ++i) {
      node.x[i] = row.outerCoordinate[i];
      node.index[i] = row.outerIndex[i];
    }
    return node;
  }

  template <std::size_t L>
  static std::array<Real, L> transposeTimes(const std::array<std::array<Real, L>, N>& g,
                                            const State& p) {
    std::array<Real, L> c{};
    for (std::size_t i = 0; i < N; ++i) {
      for (std::size_t k = 0; k < L; ++k) {
        c[k] += g[i][k] * p[i];
      }
    }
    return c;
  }

  template <std::size_t L>
  static std::array<Real, L> signed_(std::array<Real, L> c, Sense sense) {
    if (sense == Sense::kMinimize) {
      for (Real& v : c) {
        v = -v;
      }
    }
    return c;
  }

  State driftOf(const Node& node) const {
    if constexpr (requires(const Derived& d) { d.driftAt(node); }) {
      return self().driftAt(node);
    } else {
      return self().drift(node.x);
    }
  }
  auto controlGainOf(const Node& node) const {
    if constexpr (requires(const Derived& d) { d.controlGainAt(node); }) {
      return self().controlGainAt(node);
    } else {
      return self().controlGain(node.x);
    }
  }
  auto disturbanceGainOf(const Node& node) const {
    if constexpr (requires(const Derived& d) { d.disturbanceGainAt(node); }) {
      return self().disturbanceGainAt(node);
    } else {
      return self().disturbanceGain(node.x);
    }
  }

  ControlSet controlSet_;
  DisturbanceSet disturbanceSet_;
};

}  // namespace qrecover::reach
