/**
 * Natural modes of the constrained system, K x = lambda M x: Trilinos
 * Anasazi block Krylov-Schur on the shift-inverted operator
 * (K - sigma M)^-1 M in the M inner product, with a sparse direct
 * factorization (Amesos MUMPS) of K - sigma M. The shift may be negative,
 * so free assemblies (singular K) work and show their rigid-body modes.
 * Eigenvalues are the Rayleigh quotients of the converged vectors.
 */
#ifndef meshtie_solvers_modal_solver_h
#define meshtie_solvers_modal_solver_h

#include <meshtie/system/elastic_system.h>

namespace meshtie
{
  struct ModalResults
  {
    /** lambda = omega^2, ascending. */
    std::vector<double> eigenvalues;
    /** Mode shapes, max |component| = 1, constraints distributed (owned entries). */
    std::vector<TrilinosWrappers::MPI::Vector> modes;
    /** ||K x - lambda M x|| / max(||K x||, |sigma| ||M x||). */
    std::vector<double> residuals;
    double              shift = 0;
    /** Small model: every mode by a dense LAPACK solve on the free DoFs. */
    bool                dense = false;
    unsigned long long  n_free = 0;
    std::string         inner_solver;
    unsigned int        restarts = 0, operator_applications = 0;
    /** Total CG iterations of the inner solves (AMG-CG only). */
    unsigned long long inner_iterations = 0;
    double              factorization_time = 0, eigen_time = 0;
  };

  ModalResults solve_modes(const ElasticSystem &                  system,
                           const TrilinosWrappers::SparseMatrix &mass,
                           const ModalParameters &                parameters,
                           const SolverParameters &               amg_parameters);
} // namespace meshtie

#endif
