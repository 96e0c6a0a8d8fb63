#include "reactions.h"

#include <deal.II/base/mpi.h>

#include <deal.II/dofs/dof_tools.h>

#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/vector.h>

#include <algorithm>
#include <set>

namespace meshtie
{
  void
  add_loads_and_residual(const ElasticSystem &system,
                         const unsigned int   b,
                         const LinearAlgebra::distributed::Vector<double> &u_b,
                         StaticResults                                    &res,
                         LinearAlgebra::distributed::Vector<double> &residual)
  {
    const Body    &body = *system.bodies[b];
    Vector<double> local(body.fe.n_dofs_per_cell());
    // --- loads, and the residual r = K u - f of the unconstrained system
    // at the DoFs of cells that touch a support or a tie
    std::vector<types::global_dof_index> indices(body.fe.n_dofs_per_cell());
    FullMatrix<double>                   k;
    Vector<double>                       f, ku(body.fe.n_dofs_per_cell());
    for (const auto &cell : body.dof_handler.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          cell->get_dof_indices(indices);
          system.dof_map.to_global(b, indices);
          bool touches = false;
          for (const auto i : indices)
            touches = touches || system.constraints.is_constrained(i);
          system.cell_matrix_and_rhs(body, cell, k, f, touches);
          for (unsigned int i = 0; i < indices.size(); ++i)
            {
              res.applied_force[body.fe.system_to_component_index(i).first] +=
                f[i];
              res.load_magnitude += std::abs(f[i]);
            }
          if (!touches)
            continue;
          cell->get_dof_values(u_b, local);
          k.vmult(ku, local);
          ku -= f;
          for (unsigned int i = 0; i < indices.size(); ++i)
            residual(indices[i]) += ku[i];
        }
  }

  ConstraintForces
  pass_constraint_forces(const ElasticSystem                        &system,
                         const std::vector<TieLine>                 &tie_lines,
                         LinearAlgebra::distributed::Vector<double> &residual,
                         StaticResults                              &res)
  {
    const MPI_Comm comm = system.comm;
    // --- the force a tied slave DoF receives goes to its masters with the
    // weights of its constraint (chains of ties: round by round), so that a
    // support's reaction includes what the ties carry into it; the weights of
    // every line sum to one per component, so the reactions balance the loads
    // Lines of the prescribed displacements that have entries (u . n = 0:
    // u_x = a u_y + b u_z) pass on their multiplier the same way, and their
    // support then receives lambda (e_x - a e_y - b e_z), normal to the face.
    // a hanging node on a tied slave face (local refinement ending on it)
    // first passes its force to the DoFs of its coarse face, which carry the
    // ties: the interface force and traction are theirs
    if (Utilities::MPI::logical_or(!system.hanging_lines.empty(), comm) &&
        Utilities::MPI::logical_or(!tie_lines.empty(), comm))
      {
        LinearAlgebra::distributed::Vector<double> tie_row(
          system.dof_map.locally_owned, system.relevant_dofs, comm);
        for (const auto &l : tie_lines)
          if (system.dof_map.locally_owned.is_element(l.row))
            tie_row(l.row) = 1;
        tie_row.update_ghost_values();
        LinearAlgebra::distributed::Vector<double> transfer(
          system.dof_map.locally_owned, system.relevant_dofs, comm);
        for (const auto &h : system.hanging_lines)
          {
            if (!system.dof_map.locally_owned.is_element(h.first))
              continue;
            bool onto_tie = false;
            for (const auto &e : h.second)
              onto_tie = onto_tie || tie_row(e.first) > 0;
            if (!onto_tie)
              continue;
            for (const auto &e : h.second)
              transfer(e.first) += e.second * residual(h.first);
            residual(h.first) = 0;
          }
        transfer.compress(VectorOperation::add);
        for (const auto i : system.dof_map.locally_owned)
          residual(i) += transfer(i);
      }
    ConstraintForces cf;
    auto            &lambda_of     = cf.lambda_of;
    auto            &support_lines = cf.support_lines;
    {
      std::map<types::global_dof_index,
               const std::vector<std::pair<types::global_dof_index, double>> *>
        line_of;
      for (const auto &l : tie_lines)
        if (system.dof_map.locally_owned.is_element(l.row))
          {
            line_of[l.row]        = &l.entries;
            res.tie_forces[l.row] = residual(l.row);
          }
      // a hanging node passes its force to its masters with the weights of
      // its line as made, on every master (closed, the line has lost those
      // on a support, and their share of the reaction with them)
      for (const auto &h : system.hanging_lines)
        if (system.dof_map.locally_owned.is_element(h.first) &&
            line_of.count(h.first) == 0)
          line_of[h.first] = &h.second;
      for (const auto &line : system.dirichlet.get_lines())
        if (!line.entries.empty() &&
            system.dof_map.locally_owned.is_element(line.index) &&
            line_of.count(line.index) == 0)
          {
            support_lines[line.index] = line.entries;
            line_of[line.index]       = &support_lines[line.index];
          }
      std::map<types::global_dof_index, double> pending;
      for (const auto &l : line_of)
        {
          pending[l.first]  = residual(l.first);
          residual(l.first) = 0;
        }
      for (unsigned int round = 0; round <= system.bodies.size() + 4; ++round)
        {
          LinearAlgebra::distributed::Vector<double> transfer(
            system.dof_map.locally_owned, system.relevant_dofs, comm);
          double moved = 0;
          for (auto &p : pending)
            if (p.second != 0)
              {
                for (const auto &e : *line_of[p.first])
                  transfer(e.first) += e.second * p.second;
                if (support_lines.count(p.first))
                  lambda_of[p.first] += p.second;
                moved    = std::max(moved, std::abs(p.second));
                p.second = 0;
              }
          transfer.compress(VectorOperation::add);
          if (Utilities::MPI::max(moved, comm) == 0)
            break;
          for (const auto i : system.dof_map.locally_owned)
            if (transfer(i) != 0)
              {
                const auto it = pending.find(i);
                if (it != pending.end())
                  it->second += transfer(i);
                else
                  residual(i) += transfer(i);
              }
        }
    }

    return cf;
  }

  void
  collect_reactions(const ElasticSystem                              &system,
                    const LinearAlgebra::distributed::Vector<double> &residual,
                    ConstraintForces                                 &cf,
                    StaticResults                                    &res)
  {
    auto &lambda_of     = cf.lambda_of;
    auto &support_lines = cf.support_lines;
    // the residual summed over each support's constrained
    // DoFs. A DoF that several supports share (an edge between a clamped and a
    // roller face) counts once, for the support that holds it: the prescribed
    // displacements in the order of their boundary ids (the order in which
    // they were imposed), then the normal-displacement faces, whose nodes give
    // their whole residual (it is normal to the face).
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        const Body      &body  = *system.bodies[b];
        const NodalData &nd    = system.nodal_data[b];
        const auto       first = body.locally_owned_dofs.n_elements() > 0 ?
                                   body.locally_owned_dofs.nth_index_in_set(0) :
                                   0;
        const auto      &bcs   = body.parameters.boundary_conditions;
        std::vector<ReactionForce>                forces(bcs.size());
        std::vector<std::pair<int, unsigned int>> order; // (rank of the id, bc)
        for (unsigned int c = 0; c < bcs.size(); ++c)
          if (bcs[c].is_dirichlet())
            for (const auto id : bcs[c].boundary_ids)
              order.emplace_back(
                (bcs[c].type ==
                     BoundaryConditionParameters::Type::normal_displacement ?
                   1000 :
                   0) +
                  id,
                c);
        std::sort(order.begin(), order.end());
        std::set<types::global_dof_index> claimed;
        for (const auto &o : order)
          {
            const auto         &bc = bcs[o.second];
            const ComponentMask mask =
              bc.type == BoundaryConditionParameters::Type::displacement ?
                ComponentMask(
                  {bc.components[0], bc.components[1], bc.components[2]}) :
                ComponentMask(3, true);
            const IndexSet dofs = DoFTools::extract_boundary_dofs(
              body.dof_handler,
              mask,
              std::set<types::boundary_id>{
                static_cast<types::boundary_id>(o.first % 1000)});
            for (const auto i : dofs)
              if (body.locally_owned_dofs.is_element(i) &&
                  claimed.insert(i).second)
                {
                  const auto g  = system.dof_map.to_global(b, i);
                  const auto sl = support_lines.find(g);
                  if (sl == support_lines.end())
                    {
                      forces[o.second].force[nd.components[i - first]] +=
                        residual(g);
                      continue;
                    }
                  const double lambda = lambda_of[g];
                  forces[o.second].force[nd.components[i - first]] += lambda;
                  const auto first_global = system.dof_map.first_owned(b);
                  for (const auto &e : sl->second)
                    if (e.first >= first_global &&
                        e.first < first_global + nd.points.size())
                      forces[o.second]
                        .force[nd.components[e.first - first_global]] -=
                        lambda * e.second;
                }
          }
        for (unsigned int c = 0; c < bcs.size(); ++c)
          if (bcs[c].is_dirichlet())
            {
              forces[c].body      = b;
              forces[c].condition = bcs[c].name;
              res.reactions.push_back(forces[c]);
            }
      }
  }
} // namespace meshtie
