#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_tools.h>
#include <deal.II/fe/fe_values.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/output/error_estimate.h>
#include <meshtie/system/elastic_system.h>

#include <cmath>

namespace meshtie
{
  EnergyDifference
  energy_difference(
    const ElasticSystem                                           &system,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const ElasticSystem                                           &fine,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u_fine)
  {
    const MPI_Comm     comm = system.comm;
    const unsigned int n    = system.bodies.size();
    AssertThrow(fine.bodies.size() == n, ExcInternalError());
    EnergyDifference d;
    d.body_energy.assign(n, 0.);
    d.cell_energy.resize(n);
    double norm = 0, displacement_norm = 0;
    bool   match = true;
    for (unsigned int b = 0; b < n; ++b)
      {
        const Body  &coarse_body = *system.bodies[b];
        const Body  &fine_body   = *fine.bodies[b];
        const double lambda      = coarse_body.material.lambda(),
                     mu          = coarse_body.material.mu();
        const unsigned int p     = fine_body.fe.degree;
        const QGauss<3>    quadrature(p + 2);
        const UpdateFlags  flags =
          update_gradients | update_JxW_values | update_quadrature_points;
        FEValues<3>                      fv(coarse_body.mapping(),
                       coarse_body.fe,
                       quadrature,
                       flags);
        FEValues<3>                      fv_fine(fine_body.mapping(),
                            fine_body.fe,
                            quadrature,
                            flags | update_values);
        const FEValuesExtractors::Vector displacement(0);
        const unsigned int               nq = quadrature.size();
        std::vector<Tensor<2, 3>>        g(nq), g_fine(nq);
        std::vector<Tensor<1, 3>>        v_fine(nq);
        Vector<double> local(coarse_body.fe.n_dofs_per_cell()),
          local_fine(fine_body.fe.n_dofs_per_cell());
        Vector<double> c, c_fine;
        const bool     mixed = system.mixed(b);
        d.cell_energy[b].reinit(coarse_body.triangulation->n_active_cells());
        auto cell      = coarse_body.dof_handler.begin_active();
        auto cell_fine = fine_body.dof_handler.begin_active();
        for (; cell != coarse_body.dof_handler.end() &&
               cell_fine != fine_body.dof_handler.end();
             ++cell, ++cell_fine)
          {
            if (cell->is_locally_owned() != cell_fine->is_locally_owned())
              {
                match = false;
                break;
              }
            if (!cell->is_locally_owned())
              continue;
            if (cell->center().distance(cell_fine->center()) >
                1e-8 * cell->diameter())
              {
                match = false;
                break;
              }
            fv.reinit(cell);
            fv_fine.reinit(cell_fine);
            fv[displacement].get_function_gradients(u[b], g);
            fv_fine[displacement].get_function_gradients(u_fine[b], g_fine);
            fv_fine[displacement].get_function_values(u_fine[b], v_fine);
            if (mixed)
              {
                cell->get_dof_values(u[b], local);
                cell_fine->get_dof_values(u_fine[b], local_fine);
                system.cell_dilatation(coarse_body, cell, local, c);
                fine.cell_dilatation(fine_body, cell_fine, local_fine, c_fine);
              }
            double cell_sum = 0;
            for (unsigned int q = 0; q < nq; ++q)
              {
                const SymmetricTensor<2, 3> eps      = symmetrize(g[q]),
                                            eps_fine = symmetrize(g_fine[q]);
                // the dilatation the stress sees (its projection with the mixed
                // formulation)
                const double theta =
                  mixed ? system.dilatation_value(coarse_body,
                                                  c,
                                                  quadrature.point(q)) :
                          trace(eps);
                const double theta_fine =
                  mixed ? fine.dilatation_value(fine_body,
                                                c_fine,
                                                quadrature.point(q)) :
                          trace(eps_fine);
                const SymmetricTensor<2, 3> de = eps_fine - eps;
                const double                dt = theta_fine - theta;
                const double                w  = fv_fine.JxW(q);
                cell_sum += (lambda * dt * dt + 2 * mu * (de * de)) * w;
                norm += (lambda * theta_fine * theta_fine +
                         2 * mu * (eps_fine * eps_fine)) *
                        w;
                displacement_norm +=
                  (lambda + 2 * mu) * v_fine[q].norm_square() * w;
              }
            d.cell_energy[b][cell->active_cell_index()] = std::sqrt(cell_sum);
            d.body_energy[b] += cell_sum;
          }
        match = match && cell == coarse_body.dof_handler.end() &&
                cell_fine == fine_body.dof_handler.end();
      }
    if (Utilities::MPI::min(match ? 1 : 0, comm) == 0)
      throw ComputationError(
        "the error estimate compares the solution with one of one order "
        "higher on the same meshes, but the two meshes do not match cell "
        "by cell: please report this scene.");
    for (unsigned int b = 0; b < n; ++b)
      {
        d.energy += Utilities::MPI::sum(d.body_energy[b], comm);
        d.body_energy[b] =
          std::sqrt(Utilities::MPI::sum(d.body_energy[b], comm));
      }
    d.energy      = std::sqrt(d.energy);
    d.energy_norm = std::sqrt(Utilities::MPI::sum(norm, comm));
    d.displacement_norm =
      std::sqrt(Utilities::MPI::sum(displacement_norm, comm));
    return d;
  }

  TrilinosWrappers::MPI::Vector
  interpolate_to_enriched(const ElasticSystem                 &system,
                          const TrilinosWrappers::MPI::Vector &x,
                          const ElasticSystem                 &fine)
  {
    const unsigned int n = system.bodies.size();
    AssertThrow(fine.bodies.size() == n, ExcInternalError());
    TrilinosWrappers::MPI::Vector y(fine.dof_map.locally_owned, fine.comm);
    bool                          match = true;
    for (unsigned int b = 0; b < n; ++b)
      {
        const Body &coarse_body = *system.bodies[b];
        const Body &fine_body   = *fine.bodies[b];
        LinearAlgebra::distributed::Vector<double> xb;
        system.extract_body_vector(x, b, xb);
        if (!match)
          continue;
        FullMatrix<double> interpolation(fine_body.fe.n_dofs_per_cell(),
                                         coarse_body.fe.n_dofs_per_cell());
        FETools::get_interpolation_matrix(coarse_body.fe,
                                          fine_body.fe,
                                          interpolation);
        Vector<double> local(coarse_body.fe.n_dofs_per_cell()),
          local_fine(fine_body.fe.n_dofs_per_cell());
        std::vector<types::global_dof_index> indices(
          fine_body.fe.n_dofs_per_cell());
        auto cell      = coarse_body.dof_handler.begin_active();
        auto cell_fine = fine_body.dof_handler.begin_active();
        for (; cell != coarse_body.dof_handler.end() &&
               cell_fine != fine_body.dof_handler.end();
             ++cell, ++cell_fine)
          {
            if (cell->is_locally_owned() != cell_fine->is_locally_owned() ||
                (cell->is_locally_owned() &&
                 cell->center().distance(cell_fine->center()) >
                   1e-8 * cell->diameter()))
              {
                match = false;
                break;
              }
            if (!cell->is_locally_owned())
              continue;
            cell->get_dof_values(xb, local);
            interpolation.vmult(local_fine, local);
            cell_fine->get_dof_indices(indices);
            for (unsigned int k = 0; k < indices.size(); ++k)
              if (fine_body.locally_owned_dofs.is_element(indices[k]))
                y(fine.dof_map.to_global(b, indices[k])) = local_fine[k];
          }
      }
    if (Utilities::MPI::min(match ? 1 : 0, fine.comm) == 0)
      throw ComputationError(
        "the meshes of the scene and of its enrichment at p + 1 do not "
        "match cell by cell; please report this scene");
    y.compress(VectorOperation::insert);
    for (const auto i : fine.dof_map.locally_owned)
      if (fine.constraints.is_constrained(i))
        y(i) = 0.;
    y.compress(VectorOperation::insert);
    return y;
  }
} // namespace meshtie
