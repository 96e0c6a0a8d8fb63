/**
 * A cell-block preconditioner for the matrix-free elasticity operator, for
 * the p-multigrid smoother on stretched cells (graded meshes), where point
 * Jacobi degrades with the aspect ratio.
 *
 *   z = sum over cells c of  R_c^T W A_c^-1 W R_c r,
 *
 * with R_c the restriction to the DoFs of cell c, W the inverse square root
 * of the number of cells that share a DoF, and A_c a block-diagonal (by
 * displacement component) approximation of the condensed operator restricted
 * to the cell's DoFs. For component d,
 *
 *   A_c,d = sum_e k_de L_e (x) M (x) M (over the directions e) + m rho M (x) M
 * (x) M, k_de = lambda + 2 mu (e = d), mu (e != d),
 *
 * where L_e and M_e are the 1D stiffness and mass matrices of the cell's
 * extent h_e along its reference direction e, plus at either end the
 * diagonal entry of the neighbour across that face (so that on a Cartesian
 * mesh A_c,d is the restriction of the global component block exactly); a
 * boundary face whose DoFs of component d are all constrained (Dirichlet or
 * tied slave face) drops its nodes instead. A_c,d^-1 is applied by fast
 * diagonalization: L_e S_e = M_e S_e Lambda_e, S_e^T M_e S_e = I, so that
 * A^-1 = (S (x) S (x) S) diag(sum_e k_de Lambda_e + m rho)^-1 (S (x) S (x) S)^T
 * in sum-factorization form. The 1D eigenproblems depend only on the ratios
 * of the neighbours' extents to the cell's (h scales out), so each distinct
 * ratio pair is solved once per body: the memory is nine indices and three
 * extents per cell. Curved or skewed cells are treated as boxes of their
 * extents (a smoother's approximation; it stays symmetric positive definite).
 */
#ifndef meshtie_solvers_cell_block_smoother_h
#define meshtie_solvers_cell_block_smoother_h

#include <deal.II/lac/trilinos_vector.h>

#include <meshtie/system/elastic_system.h>
#include <meshtie/system/matrix_free_operator.h>

#include <array>
#include <vector>

namespace meshtie
{
  /** The largest ratio of a cell's extents along its reference directions, over
   * all bodies (collective). */
  double
  max_cell_aspect_ratio(const ElasticSystem &system);

  class CellBlockSmoother
  {
  public:
    using Vector = TrilinosWrappers::MPI::Vector;

    /** Collective: the cells' extents, neighbours and the 1D eigenproblems. */
    CellBlockSmoother(const ElasticSystem             &system,
                      const MatrixFreeElasticOperator &op);

    /** y = the preconditioned @p x at the unconstrained rows; 0 at the
     * constrained ones. */
    void
    vmult(Vector &y, const Vector &x) const;

    /** One 1D eigenproblem of unit extent: n eigenvectors (row i: node, column
     * k) and eigenvalues. */
    struct Eigen1D
    {
      std::vector<double> vectors;
      std::vector<double> values;
    };
    /** A cell's data: the 1D problem per component and direction, the extents.
     */
    struct CellData
    {
      std::array<unsigned int, 9> problem;
      std::array<double, 3>       extent;
    };

  private:
    const ElasticSystem             &system;
    const MatrixFreeElasticOperator &op;
    /** Per body: the distinct 1D problems, the cells (MatrixFree batch * width
     * + lane). */
    std::vector<std::vector<Eigen1D>>  problems;
    std::vector<std::vector<CellData>> cells;
    /** W, 1 / sqrt(cells sharing the DoF), at the owned DoFs; the scaled input.
     */
    Vector         weight;
    mutable Vector scaled;
  };
} // namespace meshtie

#endif
