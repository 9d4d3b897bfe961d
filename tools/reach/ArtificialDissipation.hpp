#pragma once
// Lax-Friedrichs numerical Hamiltonian (Osher-Shu 1991; ToolboxLS termLaxFriedrichs,
// hj_reachability artificial_dissipation.py):
//   H^(x, p-, p+) = H(x, (p- + p+)/2) + sum_i alpha_i (p+_i - p-_i)/2
// in the form the solver integrates (V_t = H^, Solver.hpp), with alpha_i >= |dH/dp_i|.
// Global: alpha_i is the largest alpha_i(x) over the grid (one number per dimension, fixed for
// time-invariant dynamics, hj_reachability's global_lax_friedrichs). Local: alpha_i(x) of the
// node itself (less smearing where the dynamics are slow). Both bounds hold for every p, so
// "local" here is local in x (ToolboxLS's local-in-p variants reduce to it for these systems).
namespace qrecover::reach {

enum class Dissipation {
  kGlobal,  ///< alpha_i = max over the grid
  kLocal,   ///< alpha_i = alpha_i(x) at the node
};

}  // namespace qrecover::reach
