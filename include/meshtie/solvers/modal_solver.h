/**
 * Natural modes of the constrained system, K x = lambda M x: Trilinos
 * Anasazi block Krylov-Schur on the shift-inverted operator
 * (K - sigma M)^-1 M in the M inner product. The inner solves of
 * (K - sigma M) y = M x are a sparse direct factorization (Amesos MUMPS)
 * reused by every step, AMG-CG on the assembled matrices, or, without any
 * matrix of the system's size, CG on the matrix-free K - sigma M with
 * p-multigrid. The shift may be negative, so free assemblies (singular K)
 * work. Their rigid-body motions are known: those that the ties reproduce
 * exactly (a Rayleigh-Ritz check) are deflated (Anasazi's auxiliary
 * vectors) and reported as the first modes. Eigenvalues are the Rayleigh
 * quotients of the converged vectors.
 */
#ifndef meshtie_solvers_modal_solver_h
#define meshtie_solvers_modal_solver_h

#include <meshtie/system/elastic_system.h>

namespace meshtie
{
  struct ModalParameters;
  struct SolverParameters;
  struct SolverPlan;

  struct ModalResults
  {
    /** lambda = omega^2, ascending. */
    std::vector<double> eigenvalues;
    /** Mode shapes, max |component| = 1, constraints distributed (owned
     * entries). */
    std::vector<TrilinosWrappers::MPI::Vector> modes;
    /** ||K x - lambda M x|| / max(||K x||, |sigma| ||M x||). */
    std::vector<double> residuals;
    double              shift = 0;
    /** Small model: every mode by a dense LAPACK solve on the free DoFs. */
    bool dense = false;
    /** Entries of 'Modal analysis' the solve did not use (a dense solve has no
     * Krylov basis). */
    std::vector<std::string> unused_entries;
    unsigned long long       n_free = 0;
    std::string              inner_solver;
    /** "Krylov-Schur" or "LOBPCG". */
    std::string  method   = "Krylov-Schur";
    unsigned int restarts = 0, operator_applications = 0;
    /** Total CG iterations of the inner solves (AMG-CG only). */
    unsigned long long inner_iterations   = 0;
    double             factorization_time = 0, eigen_time = 0;
    /** Rigid-body motions deflated (known exactly, not iterated for). */
    unsigned int n_deflated = 0;
    /** max K_ii / M_ii over the free DoFs: the scale of the pencil's round-off.
     */
    double lambda_max = 0;
    /** Matrix-free inner solves: DoFs of the coarse level of the p-multigrid.
     */
    unsigned long long coarse_dofs = 0;
    /**
     * The modes the eigen-solver converged beyond those asked for (the next
     * few, ascending, normalized as the modes): guards of the subspace
     * iteration that starts from these modes (improve_modes()).
     */
    std::vector<TrilinosWrappers::MPI::Vector> extra_modes;
    /** improve_modes(): its steps, and whether every asked mode settled. */
    unsigned int subspace_steps     = 0;
    bool         subspace_converged = true;
  };

  /**
   * The lowest modes, by the modal operator, inner solver and eigen-solver
   * of @p plan (made for @p system; its refusals checked here). @p mass is
   * the assembled mass matrix, or nullptr for the matrix-free analysis
   * (system.matrix_free set up). @p rigid_motions:
   * the supports' free rigid motions (free_rigid_motions()), deflated where
   * the ties reproduce them. A long eigen-solve prints a line on rank 0
   * every 'Progress interval' of @p amg_parameters (the operator
   * applications so far, the time), @p purpose after "eigen-solve".
   */
  ModalResults
  solve_modes(const ElasticSystem                              &system,
              const TrilinosWrappers::SparseMatrix             *mass,
              const ModalParameters                            &parameters,
              const SolverParameters                           &amg_parameters,
              const SolverPlan                                 &plan,
              const std::vector<TrilinosWrappers::MPI::Vector> &rigid_motions,
              const std::string                                &purpose = "");

  /**
   * The lowest modes of the pencil from approximate ones, @p start (owned
   * entries; the modes of the same scene at a lower order, interpolated):
   * subspace iteration with Rayleigh-Ritz. Each step corrects every vector
   * x by one solve, x - (K - sigma M)^-1 (K x - theta M x) (inverse
   * iteration in correction form: the inner solve need only be accurate
   * relative to the correction), then Rayleigh-Ritz on the block; the
   * rigid motions the ties reproduce are deflated as in solve_modes(). The
   * Ritz values bound the pencil's eigenvalues from above at every step;
   * the iteration stops when no asked mode's value moved by more than 1 %
   * of its total descent from the start (the estimate of the start's
   * error is then good to about 1 %), after at most 10 steps
   * (ModalResults::subspace_converged says whether it settled). Costs one
   * block solve per step, no eigen-solve.
   */
  ModalResults
  improve_modes(const ElasticSystem                  &system,
                const TrilinosWrappers::SparseMatrix *mass,
                const ModalParameters                &parameters,
                const SolverParameters               &amg_parameters,
                const SolverPlan                     &plan,
                const std::vector<TrilinosWrappers::MPI::Vector> &rigid_motions,
                const std::vector<TrilinosWrappers::MPI::Vector> &start,
                const std::string                                &purpose);
} // namespace meshtie

#endif
