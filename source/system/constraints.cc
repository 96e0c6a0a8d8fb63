/**
 * The one AffineConstraints of the system: the Dirichlet conditions and the
 * hanging-node lines of every body (setup_dirichlet), then the tie lines
 * with them, exchanged until every chain is known and closed
 * (setup_constraints), a cycle refused.
 */
#include <deal.II/base/mpi.h>

#include <deal.II/dofs/dof_tools.h>

#include <deal.II/numerics/vector_tools.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/system/elastic_system.h>
#include <meshtie/system/node_blocks.h>

#include <algorithm>
#include <array>
#include <limits>
#include <map>
#include <sstream>
#include <string>

namespace meshtie
{
  void
  ElasticSystem::check_contradictions(const unsigned int                b,
                                      const std::vector<Contradiction> &clashes,
                                      const double largest) const
  {
    // round-off of two expressions evaluated at one point: far below this
    const double                       tolerance = 1e-9 * largest;
    const Body                        &body      = *bodies[b];
    std::vector<const Contradiction *> real;
    double                             most = 0;
    for (const auto &c : clashes)
      if (std::abs(c.first_value - c.second_value) > tolerance)
        {
          real.push_back(&c);
          most = std::max(most, std::abs(c.first_value - c.second_value));
        }
    const auto n_real = Utilities::MPI::sum(real.size(), comm);
    if (n_real == 0)
      return;
    most = Utilities::MPI::max(most, comm);
    // the first one this rank has, where it is
    std::string here;
    if (!real.empty())
      {
        const Contradiction &c       = *real.front();
        const auto           name_of = [&](const types::boundary_id id) {
          for (const auto &bc : body.parameters.boundary_conditions)
            if (std::find(bc.boundary_ids.begin(), bc.boundary_ids.end(), id) !=
                bc.boundary_ids.end())
              return "'" + bc.name + "' (boundary id " + std::to_string(id) +
                     ")";
          return "boundary id " + std::to_string(id);
        };
        std::vector<types::global_dof_index> indices(body.fe.n_dofs_per_cell());
        std::ostringstream                   o;
        o.precision(6);
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (here.empty() && cell->is_locally_owned())
            {
              cell->get_dof_indices(indices);
              for (unsigned int i = 0; i < indices.size() && here.empty(); ++i)
                if (indices[i] == c.dof)
                  {
                    const Point<3> x =
                      body.mapping().transform_unit_to_real_cell(
                        cell, body.fe.unit_support_point(i));
                    const unsigned int comp =
                      body.fe.system_to_component_index(i).first;
                    o << "Body '" << body.parameters.name << "': the supports "
                      << name_of(c.first_id) << " and " << name_of(c.second_id)
                      << " prescribe different displacements where they meet: at ("
                      << x[0] << ", " << x[1] << ", " << x[2] << ") u_"
                      << "xyz"[comp] << " is " << c.first_value
                      << " under the first and " << c.second_value
                      << " under the second (" << n_real
                      << " DoFs differ, by up to " << most
                      << "). A DoF follows one support only, so the run would silently "
                         "drop one of them. Make them agree where they meet (e.g. a "
                         "displacement that vanishes on the shared edge), or leave that "
                         "component free in one of them ('Components').";
                    here = o.str();
                  }
            }
      }
    for (const auto &m : Utilities::MPI::all_gather(comm, here))
      if (!m.empty())
        throw InputError(m);
    throw InputError(
      "Body '" + body.parameters.name +
      "': two supports prescribe different displacements where they meet.");
  }

  void
  ElasticSystem::setup_dirichlet(const bool homogeneous)
  {
    dirichlet.clear();
    dirichlet.reinit(dof_map.locally_relevant);
    n_dirichlet_constraints = 0;
    hanging_lines.clear();
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const Body               &body = *bodies[b];
        AffineConstraints<double> local(body.locally_relevant_dofs);
        DoFTools::make_hanging_node_constraints(body.dof_handler, local);
        std::set<types::global_dof_index> hanging;
        for (const auto &line : local.get_lines())
          {
            const auto row = dof_map.to_global(b, line.index);
            hanging.insert(line.index);
            auto &entries = hanging_lines[row];
            for (const auto &e : line.entries)
              entries.emplace_back(dof_map.to_global(b, e.first), e.second);
          }
        // the prescribed displacements in the order of their boundary ids,
        // the first support of a DoF holding it (as deal.II's
        // interpolate_boundary_values into constraints does); a later one
        // that prescribes another value there contradicts it
        std::map<types::global_dof_index, std::pair<double, types::boundary_id>>
                                   held;
        std::vector<Contradiction> clashes;
        double                     largest = 0;
        for (const auto &d : loads[b].dirichlet)
          {
            std::map<types::global_dof_index, double> values;
            VectorTools::interpolate_boundary_values(body.mapping(),
                                                     body.dof_handler,
                                                     d.first,
                                                     *d.second.first,
                                                     values,
                                                     d.second.second);
            for (const auto &v : values)
              {
                largest = std::max(largest, std::abs(v.second));
                if (!local.can_store_line(v.first))
                  continue;
                if (local.is_constrained(v.first))
                  {
                    const auto h = held.find(v.first);
                    if (h != held.end() &&
                        body.locally_owned_dofs.is_element(v.first))
                      clashes.push_back({v.first,
                                         h->second.second,
                                         h->second.first,
                                         d.first,
                                         v.second});
                    continue;
                  }
                local.add_line(v.first);
                local.set_inhomogeneity(v.first, v.second);
                held[v.first] = {v.second, d.first};
              }
          }
        check_contradictions(b, clashes, Utilities::MPI::max(largest, comm));
        // u . n = 0: one component of each node eliminated in favour of the
        // others (all of them where several such faces meet); components a
        // prescribed displacement already holds are left to it
        if (!loads[b].normal_displacement.empty())
          VectorTools::compute_no_normal_flux_constraints(
            body.dof_handler,
            0,
            loads[b].normal_displacement,
            local,
            body.mapping());
        for (const auto &line : local.get_lines())
          {
            const auto row = dof_map.to_global(b, line.index);
            dirichlet.add_line(row);
            for (const auto &e : line.entries)
              dirichlet.add_entry(row, dof_map.to_global(b, e.first), e.second);
            dirichlet.set_inhomogeneity(row,
                                        homogeneous ? 0. : line.inhomogeneity);
            if (hanging.count(line.index) == 0 &&
                body.locally_owned_dofs.is_element(line.index))
              ++n_dirichlet_constraints;
          }
      }
    dirichlet.close();
    n_dirichlet_constraints =
      Utilities::MPI::sum(n_dirichlet_constraints, comm);
  }

  namespace
  {
    struct Line
    {
      std::vector<std::pair<types::global_dof_index, double>> entries;
      double                                                  inhomogeneity = 0;
    };

    IndexSet
    rows_and_columns(const std::map<types::global_dof_index, Line> &lines,
                     const IndexSet                                &base)
    {
      IndexSet                             set = base;
      std::vector<types::global_dof_index> idx;
      for (const auto &l : lines)
        {
          idx.push_back(l.first);
          for (const auto &e : l.second.entries)
            idx.push_back(e.first);
        }
      std::sort(idx.begin(), idx.end());
      idx.erase(std::unique(idx.begin(), idx.end()), idx.end());
      set.add_indices(idx.begin(), idx.end());
      set.compress();
      return set;
    }

    void
    fill(AffineConstraints<double>                     &c,
         const std::map<types::global_dof_index, Line> &lines)
    {
      for (const auto &l : lines)
        {
          c.add_line(l.first);
          c.add_entries(l.first, l.second.entries);
          c.set_inhomogeneity(l.first, l.second.inhomogeneity);
        }
    }

    /**
     * A DoF whose constraint refers, through a chain of constraints, back to
     * itself (AffineConstraints::close() does not end on such a chain in a
     * release build: it grows until memory runs out);
     * numbers::invalid_dof_index if there is none. @p chain gets the DoFs of
     * the cycle.
     */
    types::global_dof_index
    find_constraint_cycle(const std::map<types::global_dof_index, Line> &lines,
                          std::vector<types::global_dof_index>          &chain)
    {
      // iterative depth-first search: 0 unvisited, 1 on the path, 2 done
      std::map<types::global_dof_index, char> state;
      for (const auto &start : lines)
        {
          if (state[start.first] != 0)
            continue;
          std::vector<std::pair<types::global_dof_index, unsigned int>> path = {
            {start.first, 0}};
          state[start.first] = 1;
          while (!path.empty())
            {
              auto       &top     = path.back();
              const auto &entries = lines.at(top.first).entries;
              if (top.second == entries.size())
                {
                  state[top.first] = 2;
                  path.pop_back();
                  continue;
                }
              const types::global_dof_index next = entries[top.second++].first;
              if (lines.find(next) == lines.end())
                continue;
              char &st = state[next];
              if (st == 1)
                {
                  chain.clear();
                  bool on = false;
                  for (const auto &p : path)
                    if (on || p.first == next)
                      {
                        on = true;
                        chain.push_back(p.first);
                      }
                  return next;
                }
              if (st == 0)
                {
                  st = 1;
                  path.emplace_back(next, 0);
                }
            }
        }
      return numbers::invalid_dof_index;
    }
  } // namespace

  void
  ElasticSystem::make_constraints_homogeneous()
  {
    // closing is linear: the lines of homogeneous conditions close to the
    // same entries with zero inhomogeneity
    for (const auto &line : constraints.get_lines())
      if (line.inhomogeneity != 0)
        constraints.set_inhomogeneity(line.index, 0.);
    translation = Tensor<1, 3>();
  }

  void
  ElasticSystem::setup_constraints(const std::vector<TieLine> &tie_lines)
  {
    std::map<types::global_dof_index, Line> known;
    for (const auto &line : dirichlet.get_lines())
      known[line.index] = Line{line.entries, line.inhomogeneity};
    for (const auto &t : tie_lines)
      known[t.row] = Line{t.entries, 0.};
    n_tie_constraints = Utilities::MPI::sum(
      static_cast<types::global_dof_index>(tie_lines.size()), comm);

    // exchange lines until every rank knows the lines of all DoFs its lines
    // reference (chains across bodies and ranks)
    IndexSet relevant = rows_and_columns(known, dof_map.locally_relevant);
    for (unsigned int round = 0; round < 20; ++round)
      {
        AffineConstraints<double> c(relevant);
        fill(c, known);
        c.make_consistent_in_parallel(dof_map.locally_owned, relevant, comm);
        known.clear();
        for (const auto &line : c.get_lines())
          known[line.index] = Line{line.entries, line.inhomogeneity};
        const IndexSet grown = rows_and_columns(known, relevant);
        const bool     more =
          Utilities::MPI::max(static_cast<unsigned int>(grown.n_elements() !=
                                                        relevant.n_elements()),
                              comm) > 0;
        relevant = grown;
        if (!more)
          break;
      }
    // whole nodes: the assembled matrices' sparsity holds every component of
    // a node it couples (system/node_blocks.h), so those rows must be writable
    {
      std::vector<types::global_dof_index> all(relevant.begin(),
                                               relevant.end());
      complete_node_blocks(all);
      relevant_dofs = IndexSet(relevant.size());
      relevant_dofs.add_indices(all.begin(), all.end());
      relevant_dofs.compress();
    }
    {
      std::vector<types::global_dof_index> chain;
      std::string                          found;
      if (find_constraint_cycle(known, chain) != numbers::invalid_dof_index)
        {
          found = "DoFs";
          for (unsigned int i = 0; i < chain.size() && i < 8; ++i)
            found += " " + std::to_string(chain[i]) + " ->";
          found += " " + std::to_string(chain[0]);
        }
      std::string first;
      for (const auto &f : Utilities::MPI::all_gather(comm, found))
        if (first.empty())
          first = f;
      if (!first.empty())
        throw ComputationError(
          "the constraints form a cycle (" + first +
          "): a DoF's tie or boundary condition refers back to itself through other "
          "constrained DoFs, which cannot be eliminated. This is a defect of meshtie "
          "for this combination of ties and boundary conditions; as a workaround, set "
          "'Tie method = node-to-face' in subsection Contact, or move the boundary "
          "condition off the tied surface.");
    }
    constraints.clear();
    constraints.reinit(relevant_dofs);
    fill(constraints, known);
    constraints.close();
    remove_translation();
  }

  void
  ElasticSystem::remove_translation()
  {
    translation = Tensor<1, 3>();
    // the global numbering keeps the components of a node consecutive
    // (dof_map.h): component = index % 3, checked on the owned DoFs
    bool triples = true;
    for (unsigned int b = 0; b < bodies.size(); ++b)
      for (unsigned int k = 0; k < nodal_data[b].components.size(); ++k)
        triples = triples && (dof_map.first_owned(b) + k) % 3 ==
                               nodal_data[b].components[k];
    if (Utilities::MPI::logical_or(!triples, comm))
      return;
    // the prescribed values of single components (the owned plain lines)
    std::array<double, 3> sum{}, count{}, low, high;
    low.fill(std::numeric_limits<double>::max());
    high.fill(-std::numeric_limits<double>::max());
    for (const auto &line : dirichlet.get_lines())
      if (line.entries.empty() && dof_map.locally_owned.is_element(line.index))
        {
          const unsigned int c = line.index % 3;
          sum[c] += line.inhomogeneity;
          count[c] += 1;
          low[c]  = std::min(low[c], line.inhomogeneity);
          high[c] = std::max(high[c], line.inhomogeneity);
        }
    double spread = 0;
    for (unsigned int c = 0; c < 3; ++c)
      {
        sum[c]   = Utilities::MPI::sum(sum[c], comm);
        count[c] = Utilities::MPI::sum(count[c], comm);
        low[c]   = Utilities::MPI::min(low[c], comm);
        high[c]  = Utilities::MPI::max(high[c], comm);
        if (count[c] > 0)
          {
            translation[c] = sum[c] / count[c];
            spread         = std::max(spread, high[c] - low[c]);
          }
      }
    if (!(translation.norm() > 10 * spread))
      {
        translation = Tensor<1, 3>();
        return;
      }
    // u_i = sum_j a_ij u_j + b_i becomes, with u = w + t,
    // w_i = sum_j a_ij w_j + b_i + sum_j a_ij t_c(j) - t_c(i) (the ties'
    // weights sum to one per component: their lines stay homogeneous, up to
    // round-off, which is dropped)
    for (const auto &line : constraints.get_lines())
      {
        double b = line.inhomogeneity - translation[line.index % 3];
        for (const auto &e : line.entries)
          b += e.second * translation[e.first % 3];
        constraints.set_inhomogeneity(
          line.index, std::abs(b) <= 1e-12 * translation.norm() ? 0. : b);
      }
  }

  void
  ElasticSystem::add_translation(TrilinosWrappers::MPI::Vector &u) const
  {
    if (translation.norm() == 0)
      return;
    for (const auto i : dof_map.locally_owned)
      u(i) += translation[i % 3];
    u.compress(VectorOperation::add);
  }
} // namespace meshtie
