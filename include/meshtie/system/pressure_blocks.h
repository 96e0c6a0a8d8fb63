/**
 * The mixed u-p formulation of nearly incompressible bodies. In every cell
 * of such a body the dilatation div u is replaced by its L2 projection on
 * P_{p-1} (FE_DGP, discontinuous across cells), the pressure p = lambda
 * Pi(div u) is a field of its own, and the static system is the saddle point
 *
 *     [ A    B^T ] [u]   [f]     A = 2 mu e(u):e(v) (plus lambda div u div v
 *     [ B   -C   ] [p] = [0],        on the bodies without pressure),
 *                                B = (q, div v),  C = (p, q) / lambda,
 *
 * with the one AffineConstraints eliminated from the columns of u (ties and
 * supports as for the displacement formulation). C is block diagonal by
 * cells, so p is eliminated cell by cell: Kbar = A + B^T C^-1 B, the
 * stiffness the direct solver and the modal analysis assemble. An iterative
 * solve of Kbar is as badly conditioned as the displacement formulation
 * (lambda / mu), so AMG-CG solves the saddle point instead (GMRES with a
 * block triangular preconditioner: ML on A, the pressure mass scaled by
 * 3 / (2 mu) + 1 / lambda for the Schur complement): iterations that do not
 * grow as nu approaches 0.5.
 */
#ifndef meshtie_system_pressure_blocks_h
#define meshtie_system_pressure_blocks_h

#include <deal.II/base/index_set.h>

#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <vector>

namespace meshtie
{
  using namespace dealii;
  class ElasticSystem;

  class PressureBlocks
  {
  public:
    /** Number the pressure DoFs of the owned cells of mixed bodies, and the
     * sparsity of B. */
    explicit PressureBlocks(const ElasticSystem &system);

    /**
     * Store the blocks of one owned cell of a mixed body: the pressure mass
     * @p m (without 1 / lambda) and @p b = (q_a, div N_i) with the cell's
     * global displacement DoFs @p u_indices.
     */
    void
    add_cell(const unsigned int                          body,
             const unsigned int                          active_cell_index,
             const FullMatrix<double>                   &m,
             const FullMatrix<double>                   &b,
             const std::vector<types::global_dof_index> &u_indices);
    /** After the last add_cell(). */
    void
    compress();

    /** y_u += B^T x_p,  y_p = B x_u - C x_p. */
    void
    vmult_add_blocks(TrilinosWrappers::MPI::Vector       &y_u,
                     TrilinosWrappers::MPI::Vector       &y_p,
                     const TrilinosWrappers::MPI::Vector &x_u,
                     const TrilinosWrappers::MPI::Vector &x_p) const;
    /** y_u -= B^T x_p. */
    void
    subtract_transpose(TrilinosWrappers::MPI::Vector       &y_u,
                       const TrilinosWrappers::MPI::Vector &x_p) const;
    /** y = S^-1 x with S = M (3 / (2 mu) + 1 / lambda): the Schur complement's
     * stand-in. */
    void
    schur_inverse(TrilinosWrappers::MPI::Vector       &y,
                  const TrilinosWrappers::MPI::Vector &x) const;

    /** The mean diagonal entry of S over all pressure DoFs. */
    double
    mean_schur_diagonal() const;
    /** The owned pressure DoFs (a contiguous range per rank). */
    IndexSet owned;
    types::global_dof_index
    n_dofs() const
    {
      return owned.size();
    }
    std::size_t
    memory_consumption() const;

  private:
    /** y_cell = s (M or M^-1) x_cell for every cell, s a per-cell factor. */
    void
    apply_cell_blocks(TrilinosWrappers::MPI::Vector       &y,
                      const TrilinosWrappers::MPI::Vector &x,
                      const bool                           inverse,
                      const std::vector<double>           &factor) const;

    struct Cell
    {
      unsigned int first = 0, n = 0;
      /** Offset of the cell's M and M^-1 in `mass` and `inverse_mass`. */
      std::size_t offset = 0;
      bool        added  = false;
    };
    std::vector<Cell> cells;
    /** Per body, active cell index -> index in `cells` (unsigned(-1): none). */
    std::vector<std::vector<unsigned int>> cell_of;
    std::vector<double>                    mass, inverse_mass;
    /** 1 / lambda and 1 / (1 / (2 mu) + 1 / lambda) per cell. */
    std::vector<double>            c_factor, s_factor;
    TrilinosWrappers::SparseMatrix divergence;
    /** The pressure rows of B have no constraints. */
    AffineConstraints<double> no_constraints;
    /** Work vectors of the products (pressure and displacement layouts). */
    mutable TrilinosWrappers::MPI::Vector p_work, u_work;
    const ElasticSystem                  &system;
  };
} // namespace meshtie

#endif
