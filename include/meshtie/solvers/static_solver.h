/**
 * The static solve K u = f of the constrained system: CG preconditioned by
 * Trilinos ML with the six rigid-body modes as near-null space, or a direct
 * factorization (Amesos MUMPS). Both are checked on the true residual of the
 * condensed system and corrected (CG restarted, the factorization reused for
 * iterative refinement) until it is below 'Tolerance'; a solve that cannot get
 * there throws ComputationError with what it reached.
 */
#ifndef meshtie_solvers_static_solver_h
#define meshtie_solvers_static_solver_h

#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <meshtie/system/elastic_system.h>

#include <functional>
#include <memory>
#include <string>

class Epetra_MultiVector;

namespace meshtie
{
  struct SolverParameters;
  struct SolverPlan;

  /** What a solve did and cost. */
  struct SolveStatistics
  {
    std::string method;
    /** CG (checked against 'Tolerance'), or a direct or no solve. */
    bool         iterative  = false;
    unsigned int iterations = 0;
    /** ||f - K u|| / ||f|| of the condensed system, computed after the solve.
     */
    double relative_residual = 0;
    /**
     * ||f|| of that (with a matrix-free operator its constrained rows hold
     * d_i g_i): prescribed displacements can make it far larger than the
     * loads and reactions (a prescribed rigid motion has neither).
     */
    double rhs_norm = 0;
    /** Corrections u += K^-1 (f - K u) after the first solve (restarts of CG).
     */
    unsigned int refinement_steps = 0;
    /** The residual is above 'Tolerance' but at the round-off floor of f - K u.
     */
    bool at_roundoff_floor = false;
    /**
     * The estimated algebraic error |u* - u|_K / |u|_K of the solve in the
     * energy norm (u*: the exact solution of the discrete system): CG's
     * Hestenes-Stiefel estimate over its last iterations, or sqrt(r . P^-1 r)
     * after a short CG; one back-substitution of the factorization for the
     * direct solve. Negative: not estimated (the mixed formulation).
     */
    double algebraic_error = -1;
    /** CG stopped on its energy target (parameters.energy_target), not on the
     * residual. */
    bool met_energy_target = false;
    /** That floor, ~1e-14 || |K||u| + |f| || / ||f|| (0 if not computed). */
    double roundoff_floor = 0;
    double setup_time = 0, solve_time = 0;
    /** Of the set-up: the assembly of the low-order refined matrix (0 if none).
     */
    double low_order_refined_time = 0;
    /** Wall time of one matrix-vector product with K. */
    double spmv_time             = 0;
    double aggregation_threshold = 0;
    /** p-multigrid: DoFs of the trilinear level, Chebyshev degree,
     * lambda_max(D^-1 A). */
    types::global_dof_index coarse_dofs     = 0;
    unsigned int            smoother_degree = 0;
    double                  max_eigenvalue  = 0;
  };

  /**
   * The factorization of a direct solve (Amesos MUMPS), kept for more solves
   * with the same matrix: the coarse level of the p-hierarchical estimate's
   * solve (solve_static(..., keep)).
   */
  class DirectFactorization
  {
  public:
    /** Factorize @p matrix (collective). */
    explicit DirectFactorization(const TrilinosWrappers::SparseMatrix &matrix);
    ~DirectFactorization();
    /** x = K^-1 b (collective). */
    void
    solve(TrilinosWrappers::MPI::Vector       &x,
          const TrilinosWrappers::MPI::Vector &b) const;

  private:
    struct Data;
    std::unique_ptr<Data> data;
  };

  /**
   * A coarse level given to the matrix-free solve instead of p-multigrid's
   * trilinear one: its prolongation (rows: the owned DoFs of the system
   * solved, constrained rows empty; columns: the coarse system's DoFs) and a
   * solve of the coarse system. The p-hierarchical estimate solves the scene
   * at p + 1 with the scene at p as its coarse level (the factorization of a
   * direct run): two levels, Chebyshev smoothing at p + 1.
   */
  struct CoarseLevel
  {
    TrilinosWrappers::SparseMatrix prolongation;
    IndexSet                       owned;
    types::global_dof_index        n_dofs = 0;
    std::function<void(TrilinosWrappers::MPI::Vector &,
                       const TrilinosWrappers::MPI::Vector &)>
      solve;
    /** For the solver's description: "the factorization of the scene at p". */
    std::string description;
  };

  /**
   * Set up ML AMG for @p matrix (K, or K - sigma M) with the rigid-body modes
   * of @p system as near-null space; returns the aggregation threshold used.
   */
  double
  setup_amg(const ElasticSystem                  &system,
            const TrilinosWrappers::SparseMatrix &matrix,
            const SolverParameters               &parameters,
            TrilinosWrappers::PreconditionAMG    &amg,
            const bool                            low_order = false,
            const Epetra_MultiVector             *modes     = nullptr);

  /**
   * Solve for @p solution (owned entries, constraints distributed) by the
   * method and preconditioner of @p plan (made for @p system). CG stops
   * at the residual 'Tolerance' or, where parameters.energy_target > 0, once
   * its estimated relative algebraic error in energy is below that. With
   * @p condensed, the solution before the constraints are distributed is
   * kept there, and a @p condensed of this system's size is the start (a
   * warm start: the same system solved further, or an initial guess with
   * the constrained rows at their prescribed values).
   * With @p coarse (a matrix-free system): CG's preconditioner is two-level,
   * Chebyshev smoothing on the operator and that coarse level. With @p keep
   * (a direct solve): the factorization is kept there.
   */
  SolveStatistics
  solve_static(const ElasticSystem                  &system,
               const SolverParameters               &parameters,
               const SolverPlan                     &plan,
               TrilinosWrappers::MPI::Vector        &solution,
               TrilinosWrappers::MPI::Vector        *condensed = nullptr,
               const CoarseLevel                    *coarse    = nullptr,
               std::shared_ptr<DirectFactorization> *keep      = nullptr);
} // namespace meshtie

#endif
