#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_values.h>

#include <meshtie/output/modal_postprocess.h>

namespace meshtie
{
  double
  total_mass(const ElasticSystem &system)
  {
    double mass = 0;
    for (const auto &body : system.bodies)
      {
        FEValues<3> fv(body->mapping(),
                       body->scalar_fe,
                       QGauss<3>(body->parameters.fe_degree + 1),
                       update_JxW_values);
        for (const auto &cell : body->dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fv.reinit(typename Triangulation<3>::cell_iterator(cell));
              for (unsigned int q = 0; q < fv.n_quadrature_points; ++q)
                mass += body->material.density * fv.JxW(q);
            }
      }
    return Utilities::MPI::sum(mass, system.comm);
  }

  ModeMasses
  mode_masses(
    const ElasticSystem                                           &system,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &phi,
    const bool                                                     lumped)
  {
    ModeMasses   r;
    Tensor<1, 3> l;
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        const Body               &body = *system.bodies[b];
        const unsigned int        p    = body.parameters.fe_degree;
        const Quadrature<3>       q    = mass_quadrature(p, lumped);
        FEValues<3>               fv(body.mapping(),
                       body.fe,
                       q,
                       update_values | update_JxW_values);
        std::vector<Tensor<1, 3>> v(fv.n_quadrature_points);
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              fv.reinit(cell);
              fv[FEValuesExtractors::Vector(0)].get_function_values(phi[b], v);
              for (unsigned int k = 0; k < fv.n_quadrature_points; ++k)
                {
                  const double w = body.material.density * fv.JxW(k);
                  r.generalized_mass += w * v[k].norm_square();
                  l += w * v[k];
                }
            }
      }
    r.generalized_mass = Utilities::MPI::sum(r.generalized_mass, system.comm);
    for (unsigned int d = 0; d < 3; ++d)
      {
        l[d]                = Utilities::MPI::sum(l[d], system.comm);
        r.participation[d]  = l[d] / r.generalized_mass;
        r.effective_mass[d] = l[d] * l[d] / r.generalized_mass;
      }
    return r;
  }
} // namespace meshtie
