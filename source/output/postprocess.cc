#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/dofs/dof_tools.h>

#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping.h>

#include <meshtie/output/exact_solution.h>
#include <meshtie/output/postprocess.h>
#include <meshtie/output/stress_report.h>
#include <meshtie/system/rigid_modes.h>

#include <algorithm>
#include <array>
#include <set>

namespace meshtie
{
  namespace
  {
    /**
     * 2 x the strain energy density for the strain @p eps and the dilatation
     * @p theta the stress sees: trace(eps), or its projection on P_{p-1} with
     * the mixed formulation.
     */
    double
    energy_density(const SymmetricTensor<2, 3> &eps,
                   const double                 theta,
                   const double                 lambda,
                   const double                 mu)
    {
      return lambda * theta * theta + 2 * mu * (eps * eps);
    }
  } // namespace

  StaticResults
  evaluate_static(
    const ElasticSystem                                           &system,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const std::vector<TieLine>                                    &tie_lines,
    const VerificationParameters                                  &verification,
    const TransformParameters                                     &frame,
    const std::vector<Point<3>>                                   &probe_points)
  {
    StaticResults  res;
    const MPI_Comm comm = system.comm;
    const auto     exact =
      verification.exact_displacement.empty() ?
            nullptr :
            std::make_unique<ExactSolution>(verification.exact_displacement,
                                        frame,
                                        2 * assembly_extent(system).second);
    res.has_exact = exact != nullptr;

    double                                     max_u = -1;
    LinearAlgebra::distributed::Vector<double> residual(
      system.dof_map.locally_owned, system.relevant_dofs, comm);
    res.body_l2_error.assign(system.bodies.size(), 0.);
    res.body_energy_error.assign(system.bodies.size(), 0.);
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        const Body  &body   = *system.bodies[b];
        const double lambda = body.material.lambda(), mu = body.material.mu();
        const double l2_before = res.l2_error, energy_before = res.energy_error;
        const FEValuesExtractors::Vector displacement(0);

        // --- energy, errors, maximum nodal displacement
        FEValues<3>               fv(body.mapping(),
                       body.fe,
                       QGauss<3>(body.parameters.fe_degree + 2),
                       update_values | update_gradients | update_JxW_values |
                         update_quadrature_points);
        const unsigned int        nq = fv.n_quadrature_points;
        std::vector<Tensor<1, 3>> values(nq);
        std::vector<Tensor<2, 3>> grads(nq);
        std::vector<Tensor<1, 3>> exact_values(nq);
        std::vector<Tensor<2, 3>> exact_grads(nq);
        Vector<double>            local(body.fe.n_dofs_per_cell()), dilatation;
        const bool                mixed = system.mixed(b);
        const unsigned int        ns    = body.scalar_fe.n_dofs_per_cell();
        const auto unit_points = body.scalar_fe.get_unit_support_points();
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fv.reinit(cell);
              fv[displacement].get_function_values(u[b], values);
              fv[displacement].get_function_gradients(u[b], grads);
              cell->get_dof_values(u[b], local);
              if (mixed)
                system.cell_dilatation(body, cell, local, dilatation);
              if (exact)
                {
                  exact->evaluate(fv.get_quadrature_points(),
                                  exact_values,
                                  exact_grads);
                }
              for (unsigned int q = 0; q < nq; ++q)
                {
                  const SymmetricTensor<2, 3> eps = symmetrize(grads[q]);
                  // the dilatation the stress sees (projected: mixed
                  // formulation)
                  const double theta =
                    mixed ?
                      system.dilatation_value(body,
                                              dilatation,
                                              fv.get_quadrature().point(q)) :
                      trace(eps);
                  res.strain_energy +=
                    0.5 * energy_density(eps, theta, lambda, mu) * fv.JxW(q);
                  if (exact)
                    {
                      const Tensor<1, 3>         &ue = exact_values[q];
                      const SymmetricTensor<2, 3> eps_e =
                        symmetrize(exact_grads[q]);
                      const SymmetricTensor<2, 3> d = eps - eps_e;
                      const double theta_d          = theta - trace(eps_e);
                      const auto   stress           = [lambda,
                                           mu](const SymmetricTensor<2, 3> &e,
                                               const double                 t) {
                        return lambda * t * unit_symmetric_tensor<3>() +
                               2 * mu * e;
                      };
                      res.stress_error += stress(d, theta_d).norm() *
                                          stress(d, theta_d).norm() * fv.JxW(q);
                      res.stress_norm += stress(eps_e, trace(eps_e)).norm() *
                                         stress(eps_e, trace(eps_e)).norm() *
                                         fv.JxW(q);
                      res.l2_error +=
                        (values[q] - ue).norm_square() * fv.JxW(q);
                      res.l2_norm += ue.norm_square() * fv.JxW(q);
                      res.energy_error +=
                        energy_density(d, theta_d, lambda, mu) * fv.JxW(q);
                      res.energy_norm +=
                        energy_density(eps_e, trace(eps_e), lambda, mu) *
                        fv.JxW(q);
                      res.energy_scale +=
                        (lambda + 2 * mu) * ue.norm_square() * fv.JxW(q);
                      res.stress_scale += (lambda + 2 * mu) *
                                          (lambda + 2 * mu) * ue.norm_square() *
                                          fv.JxW(q);
                    }
                }
              for (unsigned int k = 0; k < ns; ++k)
                {
                  Tensor<1, 3> un;
                  for (unsigned int c = 0; c < 3; ++c)
                    un[c] = local[body.fe.component_to_system_index(c, k)];
                  // (maxima equal but for round-off, 1e-7: the first body,
                  // then the lexicographically first point, so that the
                  // place does not depend on the solve's last digits)
                  const double n = un.norm();
                  if (n > max_u * (1 + 1e-7) ||
                      (n >= max_u * (1 - 1e-7) && b <= res.max_body))
                    {
                      const Point<3> x =
                        body.mapping().transform_unit_to_real_cell(
                          cell, unit_points[k]);
                      if (n > max_u * (1 + 1e-7) || b < res.max_body ||
                          std::lexicographical_compare(&x[0],
                                                       &x[0] + 3,
                                                       &res.max_point[0],
                                                       &res.max_point[0] + 3))
                        {
                          res.max_body  = b;
                          res.max_point = x;
                        }
                      max_u = std::max(max_u, n);
                    }
                }
            }

        res.body_l2_error[b]     = res.l2_error - l2_before;
        res.body_energy_error[b] = res.energy_error - energy_before;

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
                  res.applied_force[body.fe.system_to_component_index(i)
                                      .first] += f[i];
                  res.load_magnitude += std::abs(f[i]);
                }
              if (!touches)
                continue;
              cell->get_dof_values(u[b], local);
              k.vmult(ku, local);
              ku -= f;
              for (unsigned int i = 0; i < indices.size(); ++i)
                residual(indices[i]) += ku[i];
            }
      }
    residual.compress(VectorOperation::add);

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
    std::map<types::global_dof_index, double> lambda_of;
    std::map<types::global_dof_index,
             std::vector<std::pair<types::global_dof_index, double>>>
      support_lines;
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

    // --- reactions: the residual summed over each support's constrained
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

    // --- reductions
    res.strain_energy = Utilities::MPI::sum(res.strain_energy, comm);
    for (unsigned int d = 0; d < 3; ++d)
      res.applied_force[d] = Utilities::MPI::sum(res.applied_force[d], comm);
    res.load_magnitude   = Utilities::MPI::sum(res.load_magnitude, comm);
    Tensor<1, 3> balance = res.applied_force;
    double       scale = std::max(res.applied_force.norm(), res.load_magnitude);
    for (auto &rf : res.reactions)
      {
        for (unsigned int d = 0; d < 3; ++d)
          rf.force[d] = Utilities::MPI::sum(rf.force[d], comm);
        balance += rf.force;
        scale = std::max(scale, rf.force.norm());
      }
    res.force_scale   = scale;
    res.force_balance = scale > 0 ? balance.norm() / scale : 0.;
    if (res.has_exact)
      {
        for (unsigned int b = 0; b < res.body_l2_error.size(); ++b)
          {
            res.body_l2_error[b] =
              std::sqrt(Utilities::MPI::sum(res.body_l2_error[b], comm));
            res.body_energy_error[b] =
              std::sqrt(Utilities::MPI::sum(res.body_energy_error[b], comm));
          }
        res.l2_error = std::sqrt(Utilities::MPI::sum(res.l2_error, comm));
        res.l2_norm  = std::sqrt(Utilities::MPI::sum(res.l2_norm, comm));
        res.energy_error =
          std::sqrt(Utilities::MPI::sum(res.energy_error, comm));
        res.energy_norm = std::sqrt(Utilities::MPI::sum(res.energy_norm, comm));
        res.stress_error =
          std::sqrt(Utilities::MPI::sum(res.stress_error, comm));
        res.stress_norm = std::sqrt(Utilities::MPI::sum(res.stress_norm, comm));
        // energy of a strain |u| / L: keeps relative energy errors meaningful
        // for (nearly) strain-free exact fields such as rigid motions
        const double length = 2 * assembly_extent(system).second;
        res.energy_scale =
          std::sqrt(Utilities::MPI::sum(res.energy_scale, comm)) / length;
        res.stress_scale =
          std::sqrt(Utilities::MPI::sum(res.stress_scale, comm)) / length;
      }
    {
      // of the ranks' maxima within 1e-7 of the largest, the first body and
      // point (as on one rank above)
      const auto                  global_max = Utilities::MPI::max(max_u, comm);
      const std::array<double, 5> mine       = {{max_u,
                                                 double(res.max_body),
                                                 res.max_point[0],
                                                 res.max_point[1],
                                                 res.max_point[2]}};
      const auto                  all  = Utilities::MPI::all_gather(comm, mine);
      bool                        have = false;
      std::array<double, 5>       best{};
      for (const auto &c : all)
        if (c[0] >= global_max * (1 - 1e-7) &&
            (!have || std::lexicographical_compare(
                        c.begin() + 1, c.end(), best.begin() + 1, best.end())))
          {
            best = c;
            have = true;
          }
      res.max_displacement = global_max;
      res.max_body         = static_cast<unsigned int>(best[1] + 0.5);
      res.max_point        = Point<3>(best[2], best[3], best[4]);
    }

    // --- probes (located on the curved cells, with their stress)
    for (const auto &pv : evaluate_points(system, u, probe_points))
      {
        ProbeValue p;
        p.point        = probe_points[res.probes.size()];
        p.found        = pv.found;
        p.body         = pv.body;
        p.displacement = pv.displacement;
        p.stress       = pv.stress;
        p.von_mises    = pv.von_mises;
        p.distance     = pv.distance;
        p.nearest_body = pv.nearest_body;
        res.probes.push_back(p);
      }
    return res;
  }
} // namespace meshtie
