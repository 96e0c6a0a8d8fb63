/**
 * A two-level polynomial multigrid preconditioner for the matrix-free
 * system: Chebyshev smoothing (on the matrix-free operator, preconditioned
 * by its diagonal or by cell blocks, CellBlockSmoother) at the bodies' own
 * degrees p, and one V-cycle of ML's AMG on the trilinear (p = 1) space of
 * the same cells as the coarse level.
 *
 * The coarse space is the Q1 field of every cell's vertices, body by body,
 * and the prolongation P interpolates it into the FE_Q(p) space of the same
 * cells. Ties and Dirichlet conditions are not rebuilt on the coarse level:
 * the coarse operator is the Galerkin product P^T A P of the condensed
 * system A = C^T K C, computed cell by cell (Q = C P is the interpolated
 * field with the constrained values taken from their masters), so the
 * coarse problem sees the ties exactly as the fine one does. No fine-level
 * matrix is stored: the memory is the operator's, a few vectors, P (8
 * entries per row) and the coarse matrix with its AMG (about p^-3 of the
 * DoFs). With a mass term in the operator (a modal analysis:
 * K - sigma M, MatrixFreeElasticOperator::set_mass() before the
 * constructor), the smoother's diagonal and the coarse matrix have it too
 * (the coarse mass: the consistent one of the trilinear field).
 *
 * With a given coarse level (CoarseLevel: its prolongation and its solve,
 * the p-hierarchical estimate's scene at p under its scene at p + 1), that
 * replaces the trilinear one.
 */
#ifndef meshtie_solvers_polynomial_multigrid_h
#define meshtie_solvers_polynomial_multigrid_h

#include <deal.II/dofs/dof_handler.h>

#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <meshtie/scene/dof_map.h>
#include <meshtie/solvers/cell_block_smoother.h>
#include <meshtie/solvers/solver_parameters.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/matrix_free_operator.h>

#include <memory>
#include <vector>

namespace meshtie
{
  class TrilinearTransfer;
  struct SolverPlan;

  class PolynomialMultigrid
  {
  public:
    using Vector = TrilinosWrappers::MPI::Vector;

    /**
     * Build the coarse space, the transfer, the coarse matrix and its AMG,
     * and the fine-level smoother of @p fine (whose constrained rows get the
     * diagonal of K). With @p coarse, that coarse level instead of the
     * trilinear one (kept by reference). The smoother and its degree are
     * @p plan's. Collective.
     */
    PolynomialMultigrid(const ElasticSystem       &system,
                        MatrixFreeElasticOperator &fine,
                        const SolverParameters    &parameters,
                        const SolverPlan          &plan,
                        const CoarseLevel         *coarse = nullptr);
    ~PolynomialMultigrid();

    /** z = M^-1 r: pre-smoothing, coarse correction, post-smoothing
     * (symmetric). */
    void
    vmult(Vector &z, const Vector &r) const;

    /** DoFs of the coarse (trilinear) level over all ranks. */
    types::global_dof_index
    n_coarse_dofs() const
    {
      return given_coarse ? given_coarse->n_dofs : coarse_map.n_dofs();
    }
    /** Degree of the Chebyshev smoother and the largest eigenvalue estimate of
     * D^-1 A. */
    unsigned int
    smoother_degree() const
    {
      return degree;
    }
    double
    max_eigenvalue() const
    {
      return lambda_max;
    }
    /** "Chebyshev smoothing on cell blocks" or "Chebyshev-Jacobi smoothing". */
    std::string
    smoother_description() const;
    /** The diagonal of the condensed system (K's on the constrained rows). */
    const Vector &
    diagonal() const
    {
      return diag;
    }

  private:
    const ElasticSystem             &system;
    const MatrixFreeElasticOperator &fine;
    /** The coarse level given to the constructor (null: the trilinear one). */
    const CoarseLevel                          *given_coarse = nullptr;
    std::vector<std::unique_ptr<DoFHandler<3>>> coarse_dof_handlers;
    GlobalDoFMap                                coarse_map;
    /** Prolongation: rows the fine DoFs (constrained rows empty), columns the
     * coarse ones. */
    TrilinosWrappers::SparseMatrix    prolongation;
    TrilinosWrappers::SparseMatrix    coarse_matrix;
    TrilinosWrappers::PreconditionAMG coarse_amg;
    Vector                            diag, inverse_diagonal;
    unsigned int                      degree     = 3;
    double                            lambda_max = 0;
    /** The cell-block preconditioner of the smoother (null: point Jacobi). */
    std::unique_ptr<CellBlockSmoother> blocks;
    /** 1 / d_i at the constrained rows, 0 elsewhere (with the cell blocks). */
    Vector         constrained_inverse_diagonal;
    mutable Vector residual, update, work, preconditioned;
    /** v = the smoother's preconditioner applied to v (Jacobi or cell blocks).
     */
    void
                   precondition(Vector &v) const;
    mutable Vector coarse_residual, coarse_correction;

    void
    build_coarse_space();
    void
    compute_diagonal();
    /** The trilinear coarse level: the transfer, the coarse matrix and its
     * AMG. */
    void
    build_transfer_and_coarse_matrix(const SolverParameters &parameters);
    /** The coarse matrix's sparsity: the columns every owned cell couples. */
    void
    make_coarse_sparsity(const TrilinearTransfer &transfer);
    /** The Galerkin product P^T C^T K C P (+ a M) cell by cell. */
    void
    assemble_coarse_matrix(const TrilinearTransfer &transfer);
    /** ML on the coarse matrix, the rigid-body modes at the vertices as its
     * near-null space. */
    void
    setup_coarse_amg(const SolverParameters &parameters);
    void
    estimate_max_eigenvalue();
    /** x += Chebyshev smoothing of A x = b (x = 0 on entry if @p zero_start).
     */
    void
    smooth(Vector &x, const Vector &b, const bool zero_start) const;
  };
} // namespace meshtie

#endif
