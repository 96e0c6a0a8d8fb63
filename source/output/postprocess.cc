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

#include "reactions.h"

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

    /** Body @p b's strain energy, its errors against @p exact (if any) and
     * its largest nodal displacement (this rank's) into @p res and @p max_u.
     */
    void
    integrate_body(const ElasticSystem                              &system,
                   const unsigned int                                b,
                   const LinearAlgebra::distributed::Vector<double> &u_b,
                   const ExactSolution                              *exact,
                   StaticResults                                    &res,
                   double                                           &max_u)
    {
      const Body  &body   = *system.bodies[b];
      const double lambda = body.material.lambda(), mu = body.material.mu();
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
            fv[displacement].get_function_values(u_b, values);
            fv[displacement].get_function_gradients(u_b, grads);
            cell->get_dof_values(u_b, local);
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
                    const SymmetricTensor<2, 3> d       = eps - eps_e;
                    const double                theta_d = theta - trace(eps_e);
                    const auto                  stress  = [lambda,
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
                    res.l2_error += (values[q] - ue).norm_square() * fv.JxW(q);
                    res.l2_norm += ue.norm_square() * fv.JxW(q);
                    res.energy_error +=
                      energy_density(d, theta_d, lambda, mu) * fv.JxW(q);
                    res.energy_norm +=
                      energy_density(eps_e, trace(eps_e), lambda, mu) *
                      fv.JxW(q);
                    res.energy_scale +=
                      (lambda + 2 * mu) * ue.norm_square() * fv.JxW(q);
                    res.stress_scale += (lambda + 2 * mu) * (lambda + 2 * mu) *
                                        ue.norm_square() * fv.JxW(q);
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
    }

    /** The ranks' sums and maxima: energy, loads and reactions (and their
     * balance), errors, the largest displacement and where it is. */
    void
    reduce_results(const ElasticSystem &system,
                   const double         max_u,
                   StaticResults       &res)
    {
      const MPI_Comm comm = system.comm;
      res.strain_energy   = Utilities::MPI::sum(res.strain_energy, comm);
      for (unsigned int d = 0; d < 3; ++d)
        res.applied_force[d] = Utilities::MPI::sum(res.applied_force[d], comm);
      res.load_magnitude   = Utilities::MPI::sum(res.load_magnitude, comm);
      Tensor<1, 3> balance = res.applied_force;
      double scale = std::max(res.applied_force.norm(), res.load_magnitude);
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
          res.energy_norm =
            std::sqrt(Utilities::MPI::sum(res.energy_norm, comm));
          res.stress_error =
            std::sqrt(Utilities::MPI::sum(res.stress_error, comm));
          res.stress_norm =
            std::sqrt(Utilities::MPI::sum(res.stress_norm, comm));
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
        const auto global_max            = Utilities::MPI::max(max_u, comm);
        const std::array<double, 5> mine = {{max_u,
                                             double(res.max_body),
                                             res.max_point[0],
                                             res.max_point[1],
                                             res.max_point[2]}};
        const auto            all  = Utilities::MPI::all_gather(comm, mine);
        bool                  have = false;
        std::array<double, 5> best{};
        for (const auto &c : all)
          if (c[0] >= global_max * (1 - 1e-7) &&
              (!have || std::lexicographical_compare(c.begin() + 1,
                                                     c.end(),
                                                     best.begin() + 1,
                                                     best.end())))
            {
              best = c;
              have = true;
            }
        res.max_displacement = global_max;
        res.max_body         = static_cast<unsigned int>(best[1] + 0.5);
        res.max_point        = Point<3>(best[2], best[3], best[4]);
      }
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
        const double l2_before = res.l2_error, energy_before = res.energy_error;
        integrate_body(system, b, u[b], exact.get(), res, max_u);
        res.body_l2_error[b]     = res.l2_error - l2_before;
        res.body_energy_error[b] = res.energy_error - energy_before;

        add_loads_and_residual(system, b, u[b], res, residual);
      }
    residual.compress(VectorOperation::add);

    // --- the reactions: the constrained DoFs' forces passed on along their
    // constraints, then summed per support
    ConstraintForces forces =
      pass_constraint_forces(system, tie_lines, residual, res);
    collect_reactions(system, residual, forces, res);

    reduce_results(system, max_u, res);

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
