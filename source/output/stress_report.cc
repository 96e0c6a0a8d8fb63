#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping.h>

#include <meshtie/output/exact_solution.h>
#include <meshtie/output/stress_report.h>
#include <meshtie/system/elastic_system.h>
#include <meshtie/system/rigid_modes.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace meshtie
{
  double
  von_mises(const SymmetricTensor<2, 3> &stress)
  {
    const SymmetricTensor<2, 3> s = deviator(stress);
    return std::sqrt(1.5 * (s * s));
  }

  namespace
  {
    /** a before b, coordinate by coordinate; coordinates within @p tol are
     * equal. */
    bool
    lex_less(const Point<3> &a, const Point<3> &b, const double tol)
    {
      for (unsigned int d = 0; d < 3; ++d)
        if (std::abs(a[d] - b[d]) > tol)
          return a[d] < b[d];
      return false;
    }

    SymmetricTensor<2, 3>
    stress_of(const Tensor<2, 3> &grad,
              const double        theta,
              const double        lambda,
              const double        mu)
    {
      return lambda * theta * unit_symmetric_tensor<3>() +
             2 * mu * symmetrize(grad);
    }

    /** von Mises, largest and smallest principal stress. */
    std::array<double, 3>
    figures(const SymmetricTensor<2, 3> &s)
    {
      const std::array<double, 3> e = eigenvalues(s);
      return {{von_mises(s), e[0], e[2]}};
    }
  } // namespace

  std::vector<BodyStress>
  stress_extremes(
    const ElasticSystem                                           &system,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const ExactSolution                                           *exact)
  {
    const MPI_Comm          comm   = system.comm;
    const double            length = 2 * assembly_extent(system).second;
    const double            ptol   = 1e-9 * length;
    std::vector<BodyStress> out(system.bodies.size());
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        const Body  &body   = *system.bodies[b];
        const double lambda = body.material.lambda(), mu = body.material.mu();
        const bool   mixed = system.mixed(b);
        FEValues<3>  fv(body.mapping(),
                       body.fe,
                       QGaussLobatto<3>(body.parameters.fe_degree + 2),
                       update_gradients | update_quadrature_points);
        const unsigned int        nq = fv.n_quadrature_points;
        std::vector<Tensor<2, 3>> grads(nq), exact_grads(nq);
        std::vector<Tensor<1, 3>> exact_values(nq);
        Vector<double>            local(body.fe.n_dofs_per_cell()), dilatation;
        std::vector<std::array<double, 3>> values(nq);
        const FEValuesExtractors::Vector   displacement(0);
        // the figures of one cell at its sample points (signs: the smallest
        // principal stress as its negative, so that every figure is a maximum)
        const auto sample = [&](
                              const DoFHandler<3>::active_cell_iterator &cell) {
          fv.reinit(cell);
          fv[displacement].get_function_gradients(u[b], grads);
          if (mixed)
            {
              cell->get_dof_values(u[b], local);
              system.cell_dilatation(body, cell, local, dilatation);
            }
          for (unsigned int q = 0; q < nq; ++q)
            {
              const double theta =
                mixed ? system.dilatation_value(body,
                                                dilatation,
                                                fv.get_quadrature().point(q)) :
                        trace(grads[q]);
              values[q]    = figures(stress_of(grads[q], theta, lambda, mu));
              values[q][2] = -values[q][2];
            }
        };

        // pass 1: the extremes, per cell and over the body
        std::vector<std::array<double, 3>> cell_max;
        std::array<double, 3>              extreme{{-1e300, -1e300, -1e300}};
        double                             exact_max = 0;
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              sample(cell);
              std::array<double, 3> m{{-1e300, -1e300, -1e300}};
              for (unsigned int q = 0; q < nq; ++q)
                for (unsigned int k = 0; k < 3; ++k)
                  m[k] = std::max(m[k], values[q][k]);
              cell_max.push_back(m);
              for (unsigned int k = 0; k < 3; ++k)
                extreme[k] = std::max(extreme[k], m[k]);
              if (exact)
                {
                  exact->evaluate(fv.get_quadrature_points(),
                                  exact_values,
                                  exact_grads);
                  for (unsigned int q = 0; q < nq; ++q)
                    exact_max =
                      std::max(exact_max,
                               von_mises(stress_of(exact_grads[q],
                                                   trace(exact_grads[q]),
                                                   lambda,
                                                   mu)));
                }
            }
        for (unsigned int k = 0; k < 3; ++k)
          extreme[k] = Utilities::MPI::max(extreme[k], comm);
        exact_max = Utilities::MPI::max(exact_max, comm);
        // values within 1e-5 of the extreme (of the von Mises maximum, for
        // principal stresses near zero) are equal: the first point wins
        const double          scale = std::max(extreme[0], 0.);
        std::array<double, 3> tol;
        for (unsigned int k = 0; k < 3; ++k)
          tol[k] = 1e-5 * std::max(std::abs(extreme[k]), scale);

        // pass 2: the first point of the cells that reach the extreme
        std::array<bool, 3>     have{{false, false, false}};
        std::array<Point<3>, 3> first;
        unsigned int            c = 0;
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              const std::array<double, 3> &m    = cell_max[c++];
              bool                         near = false;
              for (unsigned int k = 0; k < 3; ++k)
                near = near || m[k] >= extreme[k] - tol[k];
              if (!near)
                continue;
              sample(cell);
              for (unsigned int q = 0; q < nq; ++q)
                for (unsigned int k = 0; k < 3; ++k)
                  if (values[q][k] >= extreme[k] - tol[k] &&
                      (!have[k] ||
                       lex_less(fv.quadrature_point(q), first[k], ptol)))
                    {
                      have[k]  = true;
                      first[k] = fv.quadrature_point(q);
                    }
            }
        // the first over the ranks
        std::array<double, 12> mine;
        for (unsigned int k = 0; k < 3; ++k)
          {
            mine[4 * k] = have[k] ? 1. : 0.;
            for (unsigned int d = 0; d < 3; ++d)
              mine[4 * k + 1 + d] = first[k][d];
          }
        const auto all = Utilities::MPI::all_gather(comm, mine);
        std::array<StressExtreme *, 3> target{
          {&out[b].von_mises, &out[b].max_principal, &out[b].min_principal}};
        for (unsigned int k = 0; k < 3; ++k)
          {
            bool     any = false;
            Point<3> best;
            for (const auto &r : all)
              if (r[4 * k] > 0)
                {
                  const Point<3> p(r[4 * k + 1], r[4 * k + 2], r[4 * k + 3]);
                  if (!any || lex_less(p, best, ptol))
                    best = p;
                  any = true;
                }
            target[k]->value = k == 2 ? -extreme[k] : extreme[k];
            target[k]->point = best;
          }
        if (exact)
          {
            out[b].exact_von_mises_max = exact_max;
            for (unsigned int k = 0; k < 3; ++k)
              {
                exact->evaluate({target[k]->point}, exact_values, exact_grads);
                const auto f = figures(
                  stress_of(exact_grads[0], trace(exact_grads[0]), lambda, mu));
                target[k]->exact = f[k];
              }
          }
      }
    return out;
  }

  std::vector<PointValue>
  evaluate_points(
    const ElasticSystem                                           &system,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const std::vector<Point<3>>                                   &points)
  {
    const MPI_Comm          comm = system.comm;
    std::vector<PointValue> out(points.size());
    for (unsigned int i = 0; i < points.size(); ++i)
      {
        const PointLocation at = locate_point(system.bodies, points[i], comm);
        PointValue         &pv = out[i];
        pv.found               = at.found;
        if (!pv.found)
          {
            pv.distance     = at.distance;
            pv.nearest_body = at.nearest_body;
            continue;
          }
        pv.body                      = at.body;
        const auto    &best_cell     = at.cell;
        const Point<3> best_unit     = at.unit;
        const double   best_distance = at.distance;
        // the owner evaluates, the others add zeros
        std::array<double, 10> v{};
        if (at.mine)
          {
            const Body &body = *system.bodies[pv.body];
            FEValues<3> fv(body.mapping(),
                           body.fe,
                           Quadrature<3>(best_unit),
                           update_values | update_gradients);
            fv.reinit(best_cell);
            std::vector<Tensor<1, 3>>        values(1);
            std::vector<Tensor<2, 3>>        grads(1);
            const FEValuesExtractors::Vector displacement(0);
            fv[displacement].get_function_values(u[pv.body], values);
            fv[displacement].get_function_gradients(u[pv.body], grads);
            double theta = trace(grads[0]);
            if (system.mixed(pv.body))
              {
                Vector<double> local(body.fe.n_dofs_per_cell()), dilatation;
                best_cell->get_dof_values(u[pv.body], local);
                system.cell_dilatation(body, best_cell, local, dilatation);
                theta = system.dilatation_value(body, dilatation, best_unit);
              }
            const SymmetricTensor<2, 3> s = stress_of(grads[0],
                                                      theta,
                                                      body.material.lambda(),
                                                      body.material.mu());
            for (unsigned int d = 0; d < 3; ++d)
              v[d] = values[0][d];
            for (unsigned int k = 0; k < 6; ++k)
              v[3 + k] = s.access_raw_entry(k);
            v[9] = best_distance;
          }
        std::array<double, 10> sum;
        Utilities::MPI::sum(ArrayView<const double>(v.data(), v.size()),
                            comm,
                            ArrayView<double>(sum.data(), sum.size()));
        for (unsigned int d = 0; d < 3; ++d)
          pv.displacement[d] = sum[d];
        for (unsigned int k = 0; k < 6; ++k)
          pv.stress.access_raw_entry(k) = sum[3 + k];
        pv.von_mises = von_mises(pv.stress);
        pv.distance  = sum[9];
      }
    return out;
  }
} // namespace meshtie
