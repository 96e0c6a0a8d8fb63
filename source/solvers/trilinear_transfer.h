/**
 * The transfer between the bodies' FE_Q(p) space and the trilinear (Q1)
 * space of the same cells, the p-multigrid's coarse level: the rows of the
 * prolongation P (the Q1 field of a cell's vertices interpolated at its fine
 * nodes), also the rows of the masters that other ranks own, and on every
 * owned cell the coupling Q = C P of its constrained DoFs (their masters'
 * rows weighted by the constraints), from which PolynomialMultigrid computes
 * the Galerkin coarse matrix P^T C^T K C P cell by cell. Private to
 * solvers/.
 */
#ifndef meshtie_solvers_trilinear_transfer_h
#define meshtie_solvers_trilinear_transfer_h

#include <deal.II/dofs/dof_handler.h>

#include <deal.II/lac/trilinos_sparse_matrix.h>

#include <meshtie/scene/dof_map.h>
#include <meshtie/system/elastic_system.h>

#include <array>
#include <map>
#include <memory>
#include <vector>

namespace meshtie
{
  class TrilinearTransfer
  {
  public:
    /** A sparse row of the prolongation: coarse global columns and weights. */
    using Row = std::vector<std::pair<types::global_dof_index, double>>;

    /** The coarse columns a cell couples and Q - I of its constrained rows. */
    struct CellCoupling
    {
      std::vector<types::global_dof_index> columns;
      /** Constrained local DoFs and (Q - I) of their rows, by column position.
       */
      std::vector<unsigned int>        constrained;
      std::vector<std::vector<double>> difference;
    };

    /**
     * The P rows of the owned fine DoFs (constrained ones too) and of the
     * masters, owned elsewhere, of the constrained DoFs of owned cells.
     * Collective.
     */
    TrilinearTransfer(
      const ElasticSystem                               &system,
      const std::vector<std::unique_ptr<DoFHandler<3>>> &coarse_dof_handlers,
      const GlobalDoFMap                                &coarse_map);

    /** f(body, cell, fine global indices, coarse global indices) on every
     * owned cell, body by body. */
    template <typename F>
    void
    for_each_cell(const F &f) const;

    /** The coupling of one cell (@p cc's storage reused). */
    void
    cell_coupling(const unsigned int                          body,
                  const std::vector<types::global_dof_index> &fine_indices,
                  const std::vector<types::global_dof_index> &coarse_indices,
                  CellCoupling                               &cc) const;

    /** The prolongation matrix: rows the owned fine DoFs (constrained rows
     * empty: their values come from the constraints when the solution is
     * distributed), columns the coarse ones. Collective. */
    void
    build_prolongation(TrilinosWrappers::SparseMatrix &prolongation) const;

  private:
    const ElasticSystem                               &system;
    const std::vector<std::unique_ptr<DoFHandler<3>>> &coarse_dof_handlers;
    const GlobalDoFMap                                &coarse_map;
    types::global_dof_index                            first = 0;
    /** Per body: the Q1 shape values at the fine unit support points. */
    std::vector<std::vector<std::array<double, 8>>> table;
    std::vector<Row>                                owned_rows;
    std::map<types::global_dof_index, Row>          remote_rows;

    /** The interpolation row of fine cell DoF @p i of body @p b (from its
     * own cell's vertices, coarse global indices @p coarse). */
    void
    interpolation_row(const unsigned int                          b,
                      const unsigned int                          i,
                      const std::vector<types::global_dof_index> &coarse,
                      Row                                        &row) const;
    void
    compute_owned_rows();
    void
    fetch_remote_rows();
    const Row &
    p_row(const types::global_dof_index j) const
    {
      return system.dof_map.locally_owned.is_element(j) ?
               owned_rows[j - first] :
               remote_rows.at(j);
    }
  };

  template <typename F>
  void
  TrilinearTransfer::for_each_cell(const F &f) const
  {
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        const Body                          &body = *system.bodies[b];
        std::vector<types::global_dof_index> fine_indices(
          body.fe.n_dofs_per_cell()),
          coarse_indices(24);
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              cell->get_dof_indices(fine_indices);
              system.dof_map.to_global(b, fine_indices);
              const typename DoFHandler<3>::active_cell_iterator coarse_cell(
                &body.dof_handler.get_triangulation(),
                cell->level(),
                cell->index(),
                coarse_dof_handlers[b].get());
              coarse_cell->get_dof_indices(coarse_indices);
              coarse_map.to_global(b, coarse_indices);
              f(b, cell, fine_indices, coarse_indices);
            }
      }
  }
} // namespace meshtie

#endif
