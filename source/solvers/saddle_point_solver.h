/**
 * The mixed u-p formulation's static solve (private to solvers/; called by
 * solve_static in static_solver.cc).
 */
#ifndef meshtie_solvers_saddle_point_solver_h
#define meshtie_solvers_saddle_point_solver_h

#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_vector.h>

#include <meshtie/solvers/solver_parameters.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/elastic_system.h>

#include <functional>

namespace meshtie
{
  /**
   * The mixed formulation: GMRES on the saddle point [A B^T; B -C] (u, p)
   * = (f, 0), right-preconditioned by the block upper triangular
   * [A B^T; 0 -S]^-1 with AMG for A^-1 and S = (3 / (2 mu) + 1 / lambda) M
   * for the Schur complement B A^-1 B^T + C (measured: 23 / 35 / 35
   * iterations at nu = 0.3 / 0.499 / 0.4999 on the clamped cube, p = 2,
   * against 42 / 78 / 78 with MINRES and the block diagonal). The residual
   * is measured in the norm of the block diagonal's inverse, sqrt(r^T P^-1
   * r) with P = diag(A, S), relative to that of the right-hand side: an
   * energy (independent of units and of the scaling between u and p), and
   * equivalent to the error in the energy of A and of the pressure mass
   * uniformly in lambda / mu (the Euclidean residual of Kbar = A + B^T C^-1
   * B would weigh the pressure equation by lambda / mu). Restarted from the
   * solution until that true residual is below the tolerance.
   */
  void
  solve_saddle_point(const ElasticSystem                     &system,
                     const SolverParameters                  &prm,
                     const TrilinosWrappers::PreconditionAMG &amg,
                     const TrilinosWrappers::MPI::Vector     &f,
                     TrilinosWrappers::MPI::Vector           &solution,
                     TrilinosWrappers::MPI::Vector           &residual,
                     SolveStatistics                         &stats,
                     const std::function<bool(double)>       &good_enough);
} // namespace meshtie

#endif
