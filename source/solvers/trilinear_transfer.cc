#include "trilinear_transfer.h"

#include <deal.II/base/mpi.h>

#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <algorithm>
#include <set>

namespace meshtie
{
  namespace
  {
    /** Q1 shape function @p v (deal.II's vertex order) at unit point @p x. */
    double
    trilinear_value(const unsigned int v, const Point<3> &x)
    {
      double value = 1;
      for (unsigned int d = 0; d < 3; ++d)
        value *= ((v >> d) & 1) ? x[d] : 1 - x[d];
      return value;
    }
  } // namespace

  TrilinearTransfer::TrilinearTransfer(
    const ElasticSystem                               &system_,
    const std::vector<std::unique_ptr<DoFHandler<3>>> &coarse_dof_handlers_,
    const GlobalDoFMap                                &coarse_map_)
    : system(system_)
    , coarse_dof_handlers(coarse_dof_handlers_)
    , coarse_map(coarse_map_)
    , first(system.dof_map.locally_owned.n_elements() > 0 ?
              system.dof_map.locally_owned.nth_index_in_set(0) :
              0)
    , table(system.bodies.size())
  {
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      for (const auto &x :
           system.bodies[b]->scalar_fe.get_unit_support_points())
        {
          std::array<double, 8> t;
          for (unsigned int v = 0; v < 8; ++v)
            t[v] = trilinear_value(v, x);
          table[b].push_back(t);
        }
    compute_owned_rows();
    fetch_remote_rows();
  }

  void
  TrilinearTransfer::interpolation_row(
    const unsigned int                          b,
    const unsigned int                          i,
    const std::vector<types::global_dof_index> &coarse,
    Row                                        &row) const
  {
    const Body &body = *system.bodies[b];
    const auto  ci   = body.fe.system_to_component_index(i);
    row.clear();
    for (unsigned int v = 0; v < 8; ++v)
      {
        const double w = table[b][ci.second][v];
        if (std::abs(w) > 1e-14)
          row.emplace_back(
            coarse[coarse_dof_handlers[b]->get_fe().component_to_system_index(
              ci.first, v)],
            w);
      }
  }

  void
  TrilinearTransfer::compute_owned_rows()
  {
    // every owned fine DoF's row from the first owned cell that holds it
    const auto n_owned = system.dof_map.locally_owned.n_elements();
    owned_rows.resize(n_owned);
    std::vector<bool> done(n_owned, false);
    for_each_cell([&](const unsigned int b,
                      const auto &,
                      const auto &fine_indices,
                      const auto &coarse_indices) {
      for (unsigned int i = 0; i < fine_indices.size(); ++i)
        {
          const auto g = fine_indices[i];
          if (!system.dof_map.locally_owned.is_element(g) || done[g - first])
            continue;
          interpolation_row(b, i, coarse_indices, owned_rows[g - first]);
          done[g - first] = true;
        }
    });
  }

  void
  TrilinearTransfer::fetch_remote_rows()
  {
    // the rows of the masters of constrained DoFs on owned cells that other
    // ranks own
    const auto &cons = system.constraints;
    std::map<unsigned int, std::vector<types::global_dof_index>> requests;
    {
      std::set<types::global_dof_index> wanted;
      for_each_cell([&](const unsigned int,
                        const auto &,
                        const auto &fine_indices,
                        const auto &) {
        for (const auto g : fine_indices)
          if (cons.is_constrained(g))
            for (const auto &e : *cons.get_constraint_entries(g))
              if (!system.dof_map.locally_owned.is_element(e.first))
                wanted.insert(e.first);
      });
      for (const auto j : wanted)
        requests[system.dof_map.owner(j)].push_back(j);
    }
    const auto asked = Utilities::MPI::some_to_some(system.comm, requests);
    std::map<unsigned int, std::vector<double>> answers;
    for (const auto &a : asked)
      {
        auto &out = answers[a.first];
        for (const auto j : a.second)
          {
            const Row &r = owned_rows[j - first];
            out.push_back(r.size());
            for (const auto &e : r)
              {
                out.push_back(e.first);
                out.push_back(e.second);
              }
          }
      }
    const auto replies = Utilities::MPI::some_to_some(system.comm, answers);
    for (const auto &r : replies)
      {
        const auto &indices = requests[r.first];
        std::size_t pos     = 0;
        for (const auto j : indices)
          {
            Row               &row_j = remote_rows[j];
            const unsigned int n = static_cast<unsigned int>(r.second[pos++]);
            for (unsigned int k = 0; k < n; ++k, pos += 2)
              row_j.emplace_back(static_cast<types::global_dof_index>(
                                   r.second[pos]),
                                 r.second[pos + 1]);
          }
      }
  }

  void
  TrilinearTransfer::cell_coupling(
    const unsigned int                          b,
    const std::vector<types::global_dof_index> &fine_indices,
    const std::vector<types::global_dof_index> &coarse_indices,
    CellCoupling                               &cc) const
  {
    // Q = C P on the cell: for constrained fine DoFs the weighted rows of
    // their masters (Dirichlet: none); the columns the cell couples
    const auto &cons = system.constraints;
    cc.columns.assign(coarse_indices.begin(), coarse_indices.end());
    cc.constrained.clear();
    cc.difference.clear();
    std::vector<Row> q_rows, i_rows;
    Row              row;
    for (unsigned int i = 0; i < fine_indices.size(); ++i)
      if (cons.is_constrained(fine_indices[i]))
        {
          cc.constrained.push_back(i);
          Row q;
          for (const auto &e : *cons.get_constraint_entries(fine_indices[i]))
            for (const auto &pe : p_row(e.first))
              q.emplace_back(pe.first, e.second * pe.second);
          q_rows.push_back(q);
          interpolation_row(b, i, coarse_indices, row);
          i_rows.push_back(row);
          for (const auto &qe : q)
            if (std::find(cc.columns.begin(), cc.columns.end(), qe.first) ==
                cc.columns.end())
              cc.columns.push_back(qe.first);
        }
    for (unsigned int k = 0; k < cc.constrained.size(); ++k)
      {
        std::vector<double> diff(cc.columns.size(), 0.);
        for (const auto &qe : q_rows[k])
          diff[std::find(cc.columns.begin(), cc.columns.end(), qe.first) -
               cc.columns.begin()] += qe.second;
        for (const auto &ie : i_rows[k])
          diff[std::find(cc.columns.begin(), cc.columns.end(), ie.first) -
               cc.columns.begin()] -= ie.second;
        cc.difference.push_back(diff);
      }
  }

  void
  TrilinearTransfer::build_prolongation(
    TrilinosWrappers::SparseMatrix &prolongation) const
  {
    const auto &cons    = system.constraints;
    const auto  n_owned = system.dof_map.locally_owned.n_elements();
    TrilinosWrappers::SparsityPattern    psp(system.dof_map.locally_owned,
                                          coarse_map.locally_owned,
                                          system.comm);
    std::vector<types::global_dof_index> cols;
    for (types::global_dof_index k = 0; k < n_owned; ++k)
      if (!cons.is_constrained(first + k))
        {
          cols.clear();
          for (const auto &e : owned_rows[k])
            cols.push_back(e.first);
          psp.add_entries(first + k, cols.begin(), cols.end());
        }
    psp.compress();
    prolongation.reinit(psp);
    for (types::global_dof_index k = 0; k < n_owned; ++k)
      if (!cons.is_constrained(first + k))
        for (const auto &e : owned_rows[k])
          prolongation.set(first + k, e.first, e.second);
    prolongation.compress(VectorOperation::insert);
  }
} // namespace meshtie
