#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>

#include <deal.II/lac/lapack_full_matrix.h>

#include <meshtie/base/format.h>
#include <meshtie/solvers/modal_solver.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "modal_pencil.h"

// Small models: every mode of K_ff x = lambda M_ff x by a dense LAPACK solve
// on rank 0 (a Krylov basis would exhaust their space).
namespace meshtie
{
  namespace
  {
    using namespace modal;

    /**
     * Small models: all modes of K_ff x = lambda M_ff x on the free DoFs by
     * LAPACK (dense, on rank 0), the @p wanted lowest returned as vectors on
     * all DoFs (constrained entries 0). Krylov methods cannot serve a model
     * whose free DoFs are not many more than the modes asked for (the basis
     * exhausts the space and the orthogonalization never ends).
     */
    std::vector<std::pair<double, TrilinosWrappers::MPI::Vector>>
    dense_modes(const ElasticSystem                  &system,
                const TrilinosWrappers::SparseMatrix &mass,
                const unsigned int                    wanted)
    {
      const MPI_Comm comm = system.comm;
      // the free DoFs, numbered 0..n-1 in global order
      std::vector<types::global_dof_index> mine;
      for (const auto i : system.dof_map.locally_owned)
        if (!system.constraints.is_constrained(i))
          mine.push_back(i);
      std::vector<types::global_dof_index> free;
      for (const auto &list : Utilities::MPI::all_gather(comm, mine))
        free.insert(free.end(), list.begin(), list.end());
      std::sort(free.begin(), free.end());
      const unsigned int                              n = free.size();
      std::map<types::global_dof_index, unsigned int> index_of;
      for (unsigned int k = 0; k < n; ++k)
        index_of[free[k]] = k;
      // entries (row, column, K, M) of the owned free rows
      std::vector<double> entries;
      for (const auto i : mine)
        {
          std::map<types::global_dof_index, std::pair<double, double>> row;
          for (auto it = system.matrix.begin(i); it != system.matrix.end(i);
               ++it)
            row[it->column()].first += it->value();
          for (auto it = mass.begin(i); it != mass.end(i); ++it)
            row[it->column()].second += it->value();
          for (const auto &e : row)
            {
              const auto c = index_of.find(e.first);
              if (c == index_of.end())
                continue;
              entries.insert(entries.end(),
                             {double(index_of[i]),
                              double(c->second),
                              e.second.first,
                              e.second.second});
            }
        }
      const auto          all = Utilities::MPI::gather(comm, entries, 0);
      std::vector<double> values(wanted, 0.),
        shapes(static_cast<std::size_t>(wanted) * n, 0.);
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        {
          LAPACKFullMatrix<double> k(n, n), m(n, n);
          for (const auto &list : all)
            for (std::size_t e = 0; e + 3 < list.size(); e += 4)
              {
                k(static_cast<unsigned int>(list[e]),
                  static_cast<unsigned int>(list[e + 1])) += list[e + 2];
                m(static_cast<unsigned int>(list[e]),
                  static_cast<unsigned int>(list[e + 1])) += list[e + 3];
              }
          std::vector<Vector<double>> vectors(n, Vector<double>(n));
          k.compute_generalized_eigenvalues_symmetric(m, vectors);
          std::vector<std::pair<double, unsigned int>> order;
          for (unsigned int j = 0; j < n; ++j)
            order.emplace_back(k.eigenvalue(j).real(), j);
          std::sort(order.begin(), order.end());
          for (unsigned int j = 0; j < wanted; ++j)
            {
              values[j] = order[j].first;
              for (unsigned int r = 0; r < n; ++r)
                shapes[static_cast<std::size_t>(j) * n + r] =
                  vectors[order[j].second][r];
            }
        }
      values = Utilities::MPI::broadcast(comm, values, 0);
      shapes = Utilities::MPI::broadcast(comm, shapes, 0);
      std::vector<std::pair<double, TrilinosWrappers::MPI::Vector>> result;
      for (unsigned int j = 0; j < wanted; ++j)
        {
          TrilinosWrappers::MPI::Vector x(system.dof_map.locally_owned, comm);
          for (const auto i : mine)
            x(i) = shapes[static_cast<std::size_t>(j) * n + index_of[i]];
          x.compress(VectorOperation::insert);
          result.emplace_back(values[j], x);
        }
      return result;
    }
  } // namespace

  namespace modal
  {
    /**
     * Small models: every mode from the dense LAPACK solve of the assembled
     * matrices (exact for small models, where a Krylov basis would exhaust
     * the space), the asked ones and a few more (the guards of a subspace
     * iteration from these modes).
     */
    ModalResults
    solve_dense(const ElasticSystem                  &system,
                const TrilinosWrappers::SparseMatrix &mass,
                const ModalParameters                &prm,
                const SolverParameters               &amg_prm,
                const types::global_dof_index         n_free)
    {
      ModalResults res;
      res.inner_solver = "none (dense LAPACK eigen-solver)";
      res.shift        = 0;
      res.dense        = true;
      res.n_free       = n_free;
      // what a dense solve has no use for, where the input chose it
      if (prm.n_blocks > 0)
        res.unused_entries.push_back("'Number of blocks' = " +
                                     std::to_string(prm.n_blocks));
      if (prm.method != ModalParameters::EigenSolver::automatic)
        res.unused_entries.push_back("'Eigen-solver' = " +
                                     ModalParameters::name(prm.method));
      if (std::isfinite(prm.shift))
        res.unused_entries.push_back("'Shift' = " + num(prm.shift));
      AssembledPencil pencil(system,
                             mass,
                             0.,
                             AssembledPencil::Inner::none,
                             false,
                             amg_prm,
                             0.,
                             res.inner_solver);
      res.lambda_max = pencil.lambda_max();
      Timer              timer(system.comm, true);
      const unsigned int computed = std::min<types::global_dof_index>(
        n_free, prm.n_modes + std::max(4u, prm.n_modes / 4));
      const auto modes = dense_modes(system, mass, computed);
      res.eigen_time   = timer.wall_time();
      // residuals relative to the largest asked mode's scale (rigid modes
      // have K x ~ 0)
      const double top = std::abs(modes[prm.n_modes - 1].first);
      for (unsigned int k = 0; k < modes.size(); ++k)
        {
          Vec x = modes[k].second;
          if (k >= prm.n_modes)
            {
              system.constraints.distribute(x);
              x /= std::max(x.linfty_norm(), 1e-300);
              res.extra_modes.push_back(x);
              continue;
            }
          const auto [lambda, residual] = rayleigh_quotient(pencil, x, top);
          res.residuals.push_back(residual);
          system.constraints.distribute(x);
          x /= std::max(x.linfty_norm(), 1e-300);
          res.eigenvalues.push_back(lambda);
          res.modes.push_back(x);
        }
      return res;
    }
  } // namespace modal
} // namespace meshtie
