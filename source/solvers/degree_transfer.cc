#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <meshtie/solvers/degree_transfer.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace meshtie
{
  namespace
  {
    /** t(i, j): coarse scalar shape function j at the fine element's node i. */
    FullMatrix<double>
    interpolation_table(const FiniteElement<3> &coarse,
                        const FiniteElement<3> &fine)
    {
      const auto        &points = fine.get_unit_support_points();
      FullMatrix<double> t(points.size(), coarse.n_dofs_per_cell());
      for (unsigned int i = 0; i < points.size(); ++i)
        for (unsigned int j = 0; j < coarse.n_dofs_per_cell(); ++j)
          {
            const double w = coarse.shape_value(j, points[i]);
            t(i, j)        = std::abs(w) > 1e-13 ? w : 0.;
          }
      return t;
    }

    /**
     * [c][j]: the cell DoF of component c and scalar node j of a vector
     * element (FiniteElement::component_to_system_index searches linearly).
     */
    std::vector<std::vector<unsigned int>>
    system_indices(const FESystem<3> &fe)
    {
      std::vector<std::vector<unsigned int>> table(
        fe.n_components(),
        std::vector<unsigned int>(fe.base_element(0).n_dofs_per_cell()));
      for (unsigned int i = 0; i < fe.n_dofs_per_cell(); ++i)
        {
          const auto c             = fe.system_to_component_index(i);
          table[c.first][c.second] = i;
        }
      return table;
    }

    /** Each owned DoF of the fine system handled once, on the first cell that
     * has it. */
    struct OwnedVisits
    {
      explicit OwnedVisits(const IndexSet &owned)
        : owned(owned)
        , first(owned.n_elements() > 0 ? owned.nth_index_in_set(0) : 0)
        , done(owned.n_elements(), false)
      {}
      bool
      pending(const types::global_dof_index g) const
      {
        return owned.is_element(g) && !done[g - first];
      }
      /** True on the first visit of an owned @p g (and marks it). */
      bool
      first_time(const types::global_dof_index g)
      {
        if (!pending(g))
          return false;
        done[g - first] = true;
        return true;
      }
      const IndexSet         &owned;
      types::global_dof_index first;
      std::vector<bool>       done;
    };

    /** Per body: interpolation_table() of its coarse and fine scalar elements.
     */
    std::vector<FullMatrix<double>>
    interpolation_tables(const ElasticSystem &coarse, const ElasticSystem &fine)
    {
      std::vector<FullMatrix<double>> tables;
      for (unsigned int b = 0; b < fine.bodies.size(); ++b)
        tables.push_back(interpolation_table(coarse.bodies[b]->scalar_fe,
                                             fine.bodies[b]->scalar_fe));
      return tables;
    }

    /** Per body: system_indices() of its vector element in @p coarse. */
    std::vector<std::vector<std::vector<unsigned int>>>
    coarse_system_indices(const ElasticSystem &coarse)
    {
      std::vector<std::vector<std::vector<unsigned int>>> indices;
      for (const auto &body : coarse.bodies)
        indices.push_back(system_indices(body->fe));
      return indices;
    }

    /**
     * f(b, fine cell, coarse cell) for every cell of @p fine this rank owns,
     * with the same cell of @p coarse (checked: owned here too, the same
     * centre).
     */
    template <typename F>
    void
    for_each_cell_pair(const ElasticSystem &coarse,
                       const ElasticSystem &fine,
                       const F             &f)
    {
      AssertThrow(coarse.bodies.size() == fine.bodies.size(),
                  ExcMessage(
                    "degree transfer: the scenes have different bodies"));
      for (unsigned int b = 0; b < fine.bodies.size(); ++b)
        {
          const Body &cb = *coarse.bodies[b], &fb = *fine.bodies[b];
          AssertThrow(cb.triangulation->n_active_cells() ==
                        fb.triangulation->n_active_cells(),
                      ExcMessage("degree transfer: body " + fb.parameters.name +
                                 " has different meshes"));
          for (const auto &cell : fb.dof_handler.active_cell_iterators())
            if (cell->is_locally_owned())
              {
                const typename DoFHandler<3>::active_cell_iterator other(
                  cb.triangulation.get(),
                  cell->level(),
                  cell->index(),
                  &cb.dof_handler);
                AssertThrow(other->is_locally_owned() &&
                              (other->center() - cell->center()).norm() <=
                                1e-10 * cell->diameter(),
                            ExcMessage("degree transfer: body " +
                                       fb.parameters.name +
                                       " has different cells"));
                f(b, cell, other);
              }
        }
    }
  } // namespace

  void
  build_degree_transfer(const ElasticSystem &coarse,
                        const ElasticSystem &fine,
                        CoarseLevel         &level)
  {
    using Row         = std::vector<std::pair<types::global_dof_index, double>>;
    const auto &owned = fine.dof_map.locally_owned;
    const auto  first = owned.n_elements() > 0 ? owned.nth_index_in_set(0) : 0;
    std::vector<Row> rows(owned.n_elements());
    OwnedVisits      visits(owned);
    const auto       tables       = interpolation_tables(coarse, fine);
    const auto       coarse_index = coarse_system_indices(coarse);

    std::vector<types::global_dof_index> fi, ci;
    // per coarse DoF of the cell: itself, or its masters (none: Dirichlet)
    std::vector<Row> expansion;
    Row              merged;
    for_each_cell_pair(
      coarse,
      fine,
      [&](const unsigned int b, const auto &cell, const auto &other) {
        const FESystem<3> &ffe = fine.bodies[b]->fe,
                          &cfe = coarse.bodies[b]->fe;
        fi.resize(ffe.n_dofs_per_cell());
        ci.resize(cfe.n_dofs_per_cell());
        cell->get_dof_indices(fi);
        fine.dof_map.to_global(b, fi);
        bool any = false;
        for (unsigned int i = 0; i < fi.size(); ++i)
          if (visits.pending(fi[i]))
            any = true;
        if (!any)
          return;
        other->get_dof_indices(ci);
        coarse.dof_map.to_global(b, ci);
        expansion.resize(ci.size());
        for (unsigned int j = 0; j < ci.size(); ++j)
          {
            expansion[j].clear();
            if (const auto *entries =
                  coarse.constraints.get_constraint_entries(ci[j]))
              for (const auto &e : *entries)
                expansion[j].emplace_back(e.first, e.second);
            else if (!coarse.constraints.is_constrained(ci[j]))
              expansion[j].emplace_back(ci[j], 1.);
          }
        const FullMatrix<double> &t = tables[b];
        for (unsigned int i = 0; i < fi.size(); ++i)
          {
            const auto g = fi[i];
            if (!visits.first_time(g))
              continue;
            if (fine.constraints.is_constrained(g))
              continue;
            const auto c   = ffe.system_to_component_index(i);
            Row       &row = rows[g - first];
            for (unsigned int j = 0; j < t.n(); ++j)
              if (t(c.second, j) != 0)
                for (const auto &e : expansion[coarse_index[b][c.first][j]])
                  row.emplace_back(e.first, t(c.second, j) * e.second);
            std::sort(row.begin(), row.end());
            merged.clear();
            for (const auto &e : row)
              if (!merged.empty() && merged.back().first == e.first)
                merged.back().second += e.second;
              else
                merged.push_back(e);
            row.assign(merged.begin(), merged.end());
          }
      });

    TrilinosWrappers::SparsityPattern    sp(owned,
                                         coarse.dof_map.locally_owned,
                                         fine.comm);
    std::vector<types::global_dof_index> columns;
    for (unsigned int k = 0; k < rows.size(); ++k)
      if (!rows[k].empty())
        {
          columns.clear();
          for (const auto &e : rows[k])
            columns.push_back(e.first);
          sp.add_entries(first + k, columns.begin(), columns.end());
        }
    sp.compress();
    level.prolongation.reinit(sp);
    std::vector<double> values;
    for (unsigned int k = 0; k < rows.size(); ++k)
      if (!rows[k].empty())
        {
          columns.clear();
          values.clear();
          for (const auto &e : rows[k])
            {
              columns.push_back(e.first);
              values.push_back(e.second);
            }
          level.prolongation.set(first + k,
                                 columns.size(),
                                 columns.data(),
                                 values.data());
          Row().swap(rows[k]);
        }
    level.prolongation.compress(VectorOperation::insert);
    level.owned  = coarse.dof_map.locally_owned;
    level.n_dofs = coarse.dof_map.n_dofs();
  }

  void
  interpolate_degree(
    const ElasticSystem                                           &coarse,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const ElasticSystem                                           &fine,
    TrilinosWrappers::MPI::Vector                                 &x)
  {
    const auto &owned = fine.dof_map.locally_owned;
    x.reinit(owned, fine.comm);
    OwnedVisits visits(owned);
    const auto  tables       = interpolation_tables(coarse, fine);
    const auto  coarse_index = coarse_system_indices(coarse);
    std::vector<types::global_dof_index> fi;
    Vector<double>                       values;
    for_each_cell_pair(
      coarse,
      fine,
      [&](const unsigned int b, const auto &cell, const auto &other) {
        const FESystem<3> &ffe = fine.bodies[b]->fe,
                          &cfe = coarse.bodies[b]->fe;
        fi.resize(ffe.n_dofs_per_cell());
        cell->get_dof_indices(fi);
        fine.dof_map.to_global(b, fi);
        values.reinit(cfe.n_dofs_per_cell());
        other->get_dof_values(u[b], values);
        const FullMatrix<double> &t = tables[b];
        for (unsigned int i = 0; i < fi.size(); ++i)
          {
            const auto g = fi[i];
            if (!visits.first_time(g))
              continue;
            const auto c = ffe.system_to_component_index(i);
            double     v = 0;
            for (unsigned int j = 0; j < t.n(); ++j)
              if (t(c.second, j) != 0)
                v += t(c.second, j) * values[coarse_index[b][c.first][j]];
            // (the fine system solves for u - its translation:
            // ElasticSystem::translation)
            x(g) = fine.constraints.is_constrained(g) ?
                     fine.constraints.get_inhomogeneity(g) :
                     v - fine.translation[c.first];
          }
      });
    x.compress(VectorOperation::insert);
  }
} // namespace meshtie
