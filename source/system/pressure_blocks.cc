#include <deal.II/base/mpi.h>

#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <meshtie/system/elastic_system.h>
#include <meshtie/system/pressure_blocks.h>

namespace meshtie
{
  PressureBlocks::PressureBlocks(const ElasticSystem &system_)
    : system(system_)
  {
    const auto  &bodies  = system.bodies;
    unsigned int n_local = 0;
    std::size_t  offset  = 0;
    cell_of.resize(bodies.size());
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        if (!system.mixed(b))
          continue;
        const Body        &body = *bodies[b];
        const unsigned int np   = system.n_pressure_dofs_per_cell(b);
        const double lambda = body.material.lambda(), mu = body.material.mu();
        cell_of[b].assign(body.triangulation->n_active_cells(),
                          numbers::invalid_unsigned_int);
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              cell_of[b][cell->active_cell_index()] = cells.size();
              Cell c;
              c.first  = n_local;
              c.n      = np;
              c.offset = offset;
              cells.push_back(c);
              n_local += np;
              offset += np * np;
              c_factor.push_back(1. / lambda);
              // S = (3 / (2 mu) + 1 / lambda) M: B A^-1 B^T lies between
              // beta^2 / (2 mu) M and 3 / (2 mu) M (inf-sup constant beta);
              // measured best of 0.3 .. 6 on the clamped cube (GMRES)
              s_factor.push_back(1. / (3. / (2 * mu) + 1. / lambda));
            }
      }
    mass.resize(offset);
    inverse_mass.resize(offset);
    owned = Utilities::MPI::create_ascending_partitioning(
      system.comm, n_local)[Utilities::MPI::this_mpi_process(system.comm)];

    // B: rows of the owned pressure DoFs, columns of the displacement DoFs
    // with the constraints eliminated
    TrilinosWrappers::SparsityPattern sp(owned,
                                         system.dof_map.locally_owned,
                                         owned,
                                         system.comm);
    no_constraints.close();
    std::vector<types::global_dof_index> u_indices, p_indices;
    const types::global_dof_index        first =
      owned.n_elements() > 0 ? owned.nth_index_in_set(0) : 0;
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        if (cell_of[b].empty())
          continue;
        const Body &body = *bodies[b];
        u_indices.resize(body.fe.n_dofs_per_cell());
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              const Cell &c = cells[cell_of[b][cell->active_cell_index()]];
              cell->get_dof_indices(u_indices);
              system.dof_map.to_global(b, u_indices);
              p_indices.resize(c.n);
              for (unsigned int k = 0; k < c.n; ++k)
                p_indices[k] = first + c.first + k;
              no_constraints.add_entries_local_to_global(
                p_indices, system.constraints, u_indices, sp, false);
            }
      }
    sp.compress();
    divergence.reinit(sp);
    p_work.reinit(owned, system.comm);
    u_work.reinit(system.dof_map.locally_owned, system.comm);
  }

  void
  PressureBlocks::add_cell(
    const unsigned int                          body,
    const unsigned int                          active_cell_index,
    const FullMatrix<double>                   &m,
    const FullMatrix<double>                   &b,
    const std::vector<types::global_dof_index> &u_indices)
  {
    Cell &c = cells[cell_of[body][active_cell_index]];
    AssertDimension(m.m(), c.n);
    FullMatrix<double> inverse(m);
    inverse.gauss_jordan();
    for (unsigned int i = 0; i < c.n; ++i)
      for (unsigned int j = 0; j < c.n; ++j)
        {
          mass[c.offset + i * c.n + j]         = m(i, j);
          inverse_mass[c.offset + i * c.n + j] = inverse(i, j);
        }
    c.added                                    = true;
    const types::global_dof_index        first = owned.nth_index_in_set(0);
    std::vector<types::global_dof_index> p_indices(c.n);
    for (unsigned int k = 0; k < c.n; ++k)
      p_indices[k] = first + c.first + k;
    no_constraints.distribute_local_to_global(
      b, p_indices, system.constraints, u_indices, divergence);
  }

  void
  PressureBlocks::compress()
  {
    for (const auto &c : cells)
      AssertThrow(c.added, ExcInternalError());
    divergence.compress(VectorOperation::add);
  }

  void
  PressureBlocks::apply_cell_blocks(TrilinosWrappers::MPI::Vector       &y,
                                    const TrilinosWrappers::MPI::Vector &x,
                                    const bool                 inverse,
                                    const std::vector<double> &factor) const
  {
    const double              *xv = x.trilinos_vector()[0];
    double                    *yv = y.trilinos_vector()[0];
    const std::vector<double> &a  = inverse ? inverse_mass : mass;
    for (unsigned int k = 0; k < cells.size(); ++k)
      {
        const Cell &c = cells[k];
        for (unsigned int i = 0; i < c.n; ++i)
          {
            double s = 0;
            for (unsigned int j = 0; j < c.n; ++j)
              s += a[c.offset + i * c.n + j] * xv[c.first + j];
            yv[c.first + i] = factor[k] * s;
          }
      }
  }

  void
  PressureBlocks::vmult_add_blocks(
    TrilinosWrappers::MPI::Vector       &y_u,
    TrilinosWrappers::MPI::Vector       &y_p,
    const TrilinosWrappers::MPI::Vector &x_u,
    const TrilinosWrappers::MPI::Vector &x_p) const
  {
    divergence.Tvmult_add(y_u, x_p);
    apply_cell_blocks(p_work, x_p, false, c_factor);
    divergence.vmult(y_p, x_u);
    y_p -= p_work;
  }

  void
  PressureBlocks::subtract_transpose(
    TrilinosWrappers::MPI::Vector       &y_u,
    const TrilinosWrappers::MPI::Vector &x_p) const
  {
    divergence.Tvmult(u_work, x_p);
    y_u -= u_work;
  }

  void
  PressureBlocks::schur_inverse(TrilinosWrappers::MPI::Vector       &y,
                                const TrilinosWrappers::MPI::Vector &x) const
  {
    apply_cell_blocks(y, x, true, s_factor);
  }

  double
  PressureBlocks::mean_schur_diagonal() const
  {
    double sum = 0;
    for (unsigned int k = 0; k < cells.size(); ++k)
      for (unsigned int i = 0; i < cells[k].n; ++i)
        sum += mass[cells[k].offset + i * cells[k].n + i] / s_factor[k];
    sum = Utilities::MPI::sum(sum, system.comm);
    return owned.size() > 0 ? sum / owned.size() : 1.;
  }

  std::size_t
  PressureBlocks::memory_consumption() const
  {
    return divergence.memory_consumption() +
           (mass.size() + inverse_mass.size() + 2 * c_factor.size()) *
             sizeof(double) +
           cells.size() * sizeof(Cell);
  }
} // namespace meshtie
