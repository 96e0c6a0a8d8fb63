#include <meshtie/base/format.h>
#include <meshtie/output/error_estimate.h>
#include <meshtie/scene/point_location.h>
#include <meshtie/solvers/static_solver.h>

#include <cmath>

#include "cycle.h"

// The target mode's check of its stopping step: how much the bodies' shares
// of the quantity's change at p + 1 cancel (the p-hierarchical figure is low
// by that much where they do), from the quantity's adjoint on the estimate's
// scene at p + 1.
namespace meshtie
{
  namespace
  {
    using BodyVectors = std::vector<LinearAlgebra::distributed::Vector<double>>;

    /** The load vector of @p fine of a unit point force along @p direction
     * at the point @p at (0 where the point is in no cell). */
    TrilinosWrappers::MPI::Vector
    point_load(const ElasticSystem &fine,
               const PointLocation &at,
               const Tensor<1, 3>  &direction)
    {
      TrilinosWrappers::MPI::Vector load(fine.rhs);
      load = 0;
      if (at.found && at.mine)
        {
          const FESystem<3>                   &fe = fine.bodies[at.body]->fe;
          std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
          at.cell->get_dof_indices(dofs);
          fine.dof_map.to_global(at.body, dofs);
          Vector<double> cell_load(fe.n_dofs_per_cell());
          for (unsigned int i = 0; i < dofs.size(); ++i)
            {
              const unsigned int c = fe.system_to_component_index(i).first;
              cell_load[i] =
                fe.shape_value_component(i, at.unit, c) * direction[c];
            }
          fine.constraints.distribute_local_to_global(cell_load, dofs, load);
        }
      load.compress(VectorOperation::add);
      return load;
    }

    /**
     * z with K z = @p load on @p fine (homogeneous constraints): with the load
     * f + s l the solution is u_{p+1} + s z (the same constraints and
     * translation), solved from u_{p+1} (@p fine_solution, @p fine_condensed)
     * to a relative residual 1e-3 (the shares to 3 digits: on the split
     * cantilever 9.82 against 9.83 at 1e-5, in 23 iterations instead of 28).
     * Throws what the solve throws.
     */
    TrilinosWrappers::MPI::Vector
    adjoint(ElasticSystem                       &fine,
            const SolverPlan                    &plan,
            const SolverParameters              &solver,
            const TrilinosWrappers::MPI::Vector &fine_solution,
            const TrilinosWrappers::MPI::Vector &fine_condensed,
            const TrilinosWrappers::MPI::Vector &load)
    {
      // (the adjoint load as large as the scene's, so that w - u_{p+1}
      // keeps its digits)
      const double rhs_norm = fine.rhs.l2_norm();
      const double scale    = (rhs_norm > 0 ? rhs_norm : 1.) / load.l2_norm();
      const TrilinosWrappers::MPI::Vector saved(fine.rhs);
      fine.rhs.add(scale, load);
      SolverParameters prm = solver;
      prm.energy_target    = 0;
      prm.tolerance        = 1e-3;
      TrilinosWrappers::MPI::Vector w, start(fine_condensed);
      try
        {
          solve_static(fine,
                       prm,
                       plan,
                       w,
                       start.size() == fine.dof_map.n_dofs() ? &start :
                                                               nullptr);
        }
      catch (...)
        {
          fine.rhs = saved;
          throw;
        }
      fine.rhs = saved;
      w -= fine_solution;
      w /= scale;
      return w;
    }

    /**
     * Per body a_b(d, z), d = @p u_fine - @p u (the change at p + 1), by
     * polarization: (|d + z|_b^2 - |d - z|_b^2) / 4, the energy norms of
     * energy_difference(). Collective.
     */
    std::vector<double>
    body_shares(const ElasticSystem                 &system,
                const BodyVectors                   &u,
                const ElasticSystem                 &fine,
                const TrilinosWrappers::MPI::Vector &u_fine,
                const TrilinosWrappers::MPI::Vector &z)
    {
      const unsigned int            n = fine.bodies.size();
      BodyVectors                   plus(n), minus(n);
      TrilinosWrappers::MPI::Vector v(u_fine);
      v += z;
      for (unsigned int b = 0; b < n; ++b)
        fine.extract_body_vector(v, b, plus[b]);
      v = u_fine;
      v -= z;
      for (unsigned int b = 0; b < n; ++b)
        fine.extract_body_vector(v, b, minus[b]);
      const EnergyDifference ep = energy_difference(system, u, fine, plus);
      const EnergyDifference em = energy_difference(system, u, fine, minus);
      std::vector<double>    shares(n);
      for (unsigned int b = 0; b < n; ++b)
        shares[b] = (ep.body_energy[b] * ep.body_energy[b] -
                     em.body_energy[b] * em.body_energy[b]) /
                    4;
      return shares;
    }

    /**
     * How much the bodies' shares of a quantity's change at p + 1 cancel:
     * with the quantity's adjoint z in the space at p + 1 (K z = l), the
     * change is l(d) = a(d, z) = sum_b a_b(d, z) (d = u_{p+1} - u_p), and
     * the ratio sum_b |a_b(d, z)| / |sum_b a_b(d, z)| is 1 where every body
     * moves the quantity the same way. For a probe, l is the unit point load
     * at the probe along the change d(x) (adjoint()); for the strain energy z
     * = u_{p+1}. Returns 1 where it cannot say (one body, the mixed
     * formulation, an adjoint solve that failed: @p note says why), the
     * shares in @p shares. Collective.
     */
    double
    cancellation_ratio(const ElasticSystem                 &system,
                       const BodyVectors                   &u,
                       ElasticSystem                       &fine,
                       const SolverPlan                    &plan,
                       const SolverParameters              &solver,
                       const TrilinosWrappers::MPI::Vector &fine_solution,
                       const TrilinosWrappers::MPI::Vector &fine_condensed,
                       const Point<3>                      *probe,
                       const Tensor<1, 3>                  &direction,
                       std::vector<double>                 &shares,
                       std::string                         &note)
    {
      if (fine.bodies.size() < 2 || system.any_mixed() || fine.any_mixed())
        return 1.;
      TrilinosWrappers::MPI::Vector z(fine_solution);
      if (probe)
        {
          const TrilinosWrappers::MPI::Vector load =
            point_load(fine,
                       locate_point(fine.bodies, *probe, fine.comm),
                       direction);
          if (!(load.l2_norm() > 0))
            return 1.;
          try
            {
              z = adjoint(
                fine, plan, solver, fine_solution, fine_condensed, load);
            }
          catch (const std::exception &e)
            {
              note = std::string("its adjoint solve failed: ") + e.what();
              return 1.;
            }
        }
      shares     = body_shares(system, u, fine, fine_solution, z);
      double sum = 0, sum_abs = 0;
      for (const double x : shares)
        {
          sum += x;
          sum_abs += std::abs(x);
        }
      if (!(sum_abs > 0))
        return 1.;
      return std::abs(sum) > 0 ? sum_abs / std::abs(sum) : 1e300;
    }
    /** Step @p step's line of the log where the bodies' @p shares of the
     * quantity's change at p + 1 cancel by @p ratio. */
    std::string
    cancellation_line(const unsigned int                        step,
                      const std::string                        &quantity,
                      const std::vector<std::unique_ptr<Body>> &bodies,
                      const std::vector<double>                &shares,
                      const double                              raw,
                      const double                              ratio)
    {
      // (relative as the estimate: the shares sum to +- the p-hierarchical
      // figure @p raw, their magnitudes to @p ratio times it)
      double sum = 0;
      for (const double x : shares)
        sum += x;
      const double       unit = std::abs(sum) > 0 ? raw / std::abs(sum) : 0.;
      std::ostringstream o;
      o << "Target step " << step
        << ": the bodies' shares of the change of the " << quantity
        << " at p + 1 cancel (";
      for (unsigned int b = 0; b < shares.size() && b < bodies.size(); ++b)
        o << (b > 0 ? ", " : "") << bodies[b]->parameters.name << ' '
          << (shares[b] >= 0 ? "+" : "") << num(shares[b] * unit, 3);
      o << "): the estimate is the sum of their magnitudes, " << num(ratio, 3)
        << " x the p-hierarchical one\n";
      return o.str();
    }

  } // namespace

  double
  Simulator::target_cancellation(Cycle             &cy,
                                 const unsigned int step,
                                 const double       raw,
                                 const double       factor)
  {
    const std::unique_ptr<Cycle::Enriched> enriched =
      std::move(cy.target_enriched);
    auto u = std::move(cy.target_u);
    // (a copy of a ghosted vector: its ghost values read anew)
    for (auto &v : u)
      v.update_ghost_values();
    using TQ       = TargetAccuracyParameters::Quantity;
    const auto &tp = parameters.target;
    if (!enriched || (tp.quantity == TQ::probe &&
                      tp.probe >= cy.estimate.probe_value.size()))
      return factor;
    const bool         of_probe = tp.quantity == TQ::probe;
    const Tensor<1, 3> change   = of_probe ? cy.estimate.probe_fine[tp.probe] -
                                             cy.estimate.probe_value[tp.probe] :
                                             Tensor<1, 3>();
    if (of_probe && !(change.norm() > 0))
      return factor;
    std::string         note;
    std::vector<double> shares;
    const double        ratio =
      cancellation_ratio(*cy.system,
                         u,
                         *enriched->cycle->system,
                         enriched->cycle->plan,
                         parameters.solver,
                         enriched->solution,
                         enriched->condensed,
                         of_probe ? &parameters.output.probe_points[tp.probe] :
                                    nullptr,
                         of_probe ? change / change.norm() : change,
                         shares,
                         note);
    if (!note.empty())
      pcout << "Warning: how much the bodies' shares of the estimate of the "
            << tp.quantity_name() << " cancel is not known (" << note
            << "): the estimate is the p-hierarchical one\n";
    if (!(ratio > factor))
      return factor;
    pcout << cancellation_line(
      step, tp.quantity_name(), cy.bodies, shares, raw, ratio);
    return ratio;
  }
} // namespace meshtie
