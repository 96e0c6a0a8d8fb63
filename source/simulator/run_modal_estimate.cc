#include <deal.II/base/timer.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/output/error_estimate.h>
#include <meshtie/output/modal_postprocess.h>
#include <meshtie/solvers/modal_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "cycle.h"

// The modal analysis' estimate of its own discretisation error: the
// eigen-problem again with every order raised by one (p-hierarchical).
//
// The i-th eigenvalue of a Galerkin discretisation converges to the i-th
// eigenvalue of the continuum (from above where the spaces are conforming
// and the mass consistent), so the estimate of the i-th frequency is its
// difference from the enriched i-th frequency: no matching of mode shapes,
// which is ill-defined for repeated frequencies. For the mode shape, with
// ||u||_M = 1, lambda_h - lambda = ||u - u_h||_E^2 - lambda ||u - u_h||_M^2:
// the relative energy error of the shape is sqrt((lambda_h - lambda) /
// lambda) up to the higher-order M term, for a repeated eigenvalue that of
// its eigenspace. With a lumped mass that identity does not hold (the
// variational crime moves eigenvalues either way), and no shape estimate is
// given. (Measured on the free split cube, mortar, p = 2 | 3: on the modes
// that are not repeated, the identity and the direct energy difference of
// the p and p + 1 shapes, unit in M and of one sign, agree within 0.3-1.2 %;
// on repeated ones the direct difference compares two bases of the
// eigenspace and means nothing.)
namespace meshtie
{
  namespace
  {
    /**
     * Below this relative eigenvalue difference the estimate is the
     * eigen-solves' noise. The Rayleigh quotients are accurate to about the
     * square of the relative residual, but the inner solves of the iterative
     * eigen-solvers only to their tolerance; and 1e-8 whatever the
     * tolerance -- except those of the subspace iteration (@p by_subspace),
     * exact products of K and M on its Ritz vectors, whose values err by the
     * square of the residual (their convergence is the iteration's own test,
     * on the values). Rounded up to a power of ten, of the eigenvalue: the
     * frequency's is half of it, the mode shape's its square root.
     */
    double
    modal_noise_floor(const ModalResults &res,
                      const ModalResults &fres,
                      const double        tolerance,
                      const bool          by_subspace)
    {
      const double largest_fine_residual =
        fres.residuals.empty() ?
          0. :
          *std::max_element(fres.residuals.begin(), fres.residuals.end());
      const double largest_residual =
        std::max(res.residuals.empty() ?
                   0. :
                   *std::max_element(res.residuals.begin(),
                                     res.residuals.end()),
                 by_subspace ? largest_fine_residual * largest_fine_residual :
                               largest_fine_residual);
      return std::pow(10.,
                      std::ceil(std::log10(std::max(
                                  {1e-8, tolerance, largest_residual})) -
                                1e-9));
    }

    /** Per mode: the frequencies at p and p + 1, the relative error of the
     * frequency and (consistent mass) of the shape in energy; NaN for rigid
     * modes. */
    void
    per_mode_estimates(const ModalResults &res,
                       const ModalResults &fres,
                       const bool          lumped_mass,
                       ModalEstimate      &est)
    {
      const unsigned int n   = res.eigenvalues.size();
      const double       nan = std::numeric_limits<double>::quiet_NaN();
      est.frequency.assign(n, nan);
      est.shape.assign(n, nan);
      est.enriched.assign(n, nan);
      est.value.assign(n, nan);
      const double rigid_threshold =
        1e-12 * std::max(res.lambda_max, fres.lambda_max);
      for (unsigned int i = 0; i < n && i < fres.eigenvalues.size(); ++i)
        {
          const double lambda      = res.eigenvalues[i],
                       lambda_fine = fres.eigenvalues[i];
          est.value[i] = (lambda < 0 ? -1. : 1.) * std::sqrt(std::abs(lambda)) /
                         (2 * numbers::PI);
          est.enriched[i] = (lambda_fine < 0 ? -1. : 1.) *
                            std::sqrt(std::abs(lambda_fine)) /
                            (2 * numbers::PI);
          if (std::abs(lambda) <= rigid_threshold ||
              std::abs(lambda_fine) <= rigid_threshold)
            continue;
          const double f      = std::sqrt(std::abs(lambda)),
                       f_fine = std::sqrt(std::abs(lambda_fine));
          est.frequency[i]    = std::abs(f - f_fine) / f_fine;
          if (!lumped_mass)
            est.shape[i] =
              std::sqrt(std::abs(lambda - lambda_fine) / std::abs(lambda_fine));
        }
    }

    /**
     * The cell indicator of mode @p m (the target mode's marking): the
     * energy of the difference of its p and p + 1 shapes, each unit in M and
     * of the sign that makes them closest; for a repeated frequency (the
     * modes within 1e-6 of its eigenvalue at both orders) the root sum of
     * squares over its eigenspace's modes, whose bases differ by a rotation
     * but whose error sits in the same cells.
     */
    std::vector<Vector<float>>
    mode_indicator(const ElasticSystem &system,
                   const ModalResults  &res,
                   const ElasticSystem &fine_system,
                   const ModalResults  &fres,
                   const unsigned int   m,
                   const bool           lumped_mass)
    {
      const unsigned int n    = res.eigenvalues.size();
      auto               unit = [&](const ElasticSystem                 &sys,
                      const TrilinosWrappers::MPI::Vector &v,
                      const double                         sign) {
        std::vector<LinearAlgebra::distributed::Vector<double>> phi(
          sys.bodies.size());
        for (unsigned int b = 0; b < sys.bodies.size(); ++b)
          sys.extract_body_vector(v, b, phi[b]);
        const double mass = mode_masses(sys, phi, lumped_mass).generalized_mass;
        for (auto &x : phi)
          x *= sign / std::sqrt(mass);
        return phi;
      };
      auto close = [](const std::vector<double> &l,
                      const unsigned int         i,
                      const unsigned int         j) {
        return std::abs(l[i] - l[j]) <= 1e-6 * std::abs(l[i]);
      };
      std::vector<Vector<float>> sum;
      for (unsigned int j = 0; j < n && j < fres.eigenvalues.size(); ++j)
        {
          if (!(close(res.eigenvalues, m, j) && close(fres.eigenvalues, m, j)))
            continue;
          const auto coarse = unit(system, res.modes[j], 1.);
          const auto plus   = energy_difference(
            system, coarse, fine_system, unit(fine_system, fres.modes[j], 1.));
          const auto minus = energy_difference(
            system, coarse, fine_system, unit(fine_system, fres.modes[j], -1.));
          const auto &d = plus.energy <= minus.energy ? plus : minus;
          if (sum.empty())
            {
              sum = d.cell_energy;
              for (auto &v : sum)
                v.scale(v);
            }
          else
            for (unsigned int b = 0; b < sum.size(); ++b)
              for (unsigned int c = 0; c < sum[b].size(); ++c)
                sum[b][c] += d.cell_energy[b][c] * d.cell_energy[b][c];
        }
      for (auto &v : sum)
        for (auto &x : v)
          x = std::sqrt(x);
      return sum;
    }

    /** The warning of a subspace iteration at p + 1 that did not settle in
     * @p steps. */
    std::string
    subspace_warning(const unsigned int steps)
    {
      return "Warning: the subspace iteration of the modal error estimate (at "
             "p + 1, from the modes at p) did not settle in " +
             std::to_string(steps) +
             " steps: the estimates may be low by more than 1 %. 'Modal solve "
             "at p + 1 = eigen-solver' in subsection 'Error estimate' solves "
             "the enriched problem whole.\n";
    }

    /** How the modes at p + 1 were solved, and what it cost, into the
     * estimate's summary.json entry @p je. */
    void
    add_enriched_solve(const ModalResults  &fres,
                       const ModalEstimate &est,
                       Json                &je)
    {
      const bool subspace = fres.method == "subspace iteration";
      je["solve"] =
        subspace ?
          "subspace iteration from the modes at p" :
          "eigen-solver (" +
            (fres.dense ? std::string("dense LAPACK") : fres.method) + ")";
      if (subspace)
        {
          je["subspace_steps"]     = fres.subspace_steps;
          je["subspace_converged"] = fres.subspace_converged;
          je["inner_solver"]       = fres.inner_solver;
          je["inner_iterations"]   = fres.inner_iterations;
          je["setup_s"]            = fres.factorization_time;
          je["iteration_s"]        = fres.eigen_time;
        }
      je["enriched_dofs"] = est.enriched_dofs;
      je["time_s"]        = est.time;
      je["noise_floor"]   = est.floor;
    }
  } // namespace

  ModalEstimate
  Simulator::estimate_modal_error(Cycle &cy, const ModalResults &res)
  {
    using Method = ErrorEstimateParameters::Method;
    ModalEstimate est;
    if (parameters.error_estimate.method == Method::none ||
        !parameters.error_estimate.modes)
      return est;
    Json je;
    je["method"] = "p-hierarchical";
    for (const auto &body : cy.bodies)
      if (body->parameters.fe_degree + cy.degree_increment >= 8)
        {
          pcout
            << "Error estimate of the modes: none (body "
            << body->parameters.name
            << " has p = 8, the highest order; the p-hierarchical estimate needs p + 1)\n";
          je["method"] = "none";
          je["reason"] = "a body has p = 8, the highest order";
          cy.json["modal_error_estimate"] = je;
          return est;
        }

    Timer             wall(comm, true);
    Cycle             fine(cy.index, comm);
    ModalResults      fres;
    const std::string failure = quietly([&] {
      build_enriched(cy, fine);
      // as run_modal_analysis(): the supports at zero value, and the mixed
      // formulation's pressure eliminated
      if (parameters.statics)
        fine.system->make_constraints_homogeneous();
      if (fine.system->pressure)
        fine.system->assemble();
      if (parameters.error_estimate.modes_by_subspace_iteration)
        {
          // from the modes at p and the guards the eigen-solver converged
          std::vector<TrilinosWrappers::MPI::Vector> start;
          for (const auto *list : {&res.modes, &res.extra_modes})
            for (const auto &x : *list)
              start.push_back(
                interpolate_to_enriched(*cy.system, x, *fine.system));
          fres = solve_modal_system(fine, false, &start);
        }
      else
        fres = solve_modal_system(fine, false);
    });
    wall.stop();
    if (!failure.empty())
      {
        if (parameters.error_estimate.method == Method::p_hierarchical)
          throw ComputationError(
            "the p-hierarchical error estimate of the modes ('Method = "
            "p-hierarchical' in subsection Error estimate) could not solve "
            "the eigen-problem at p + 1: " +
            failure);
        pcout
          << "Warning: no error estimate of the modes: the eigen-problem at p + 1 failed: "
          << failure << '\n';
        je["method"]                    = "none";
        je["reason"]                    = failure;
        cy.json["modal_error_estimate"] = je;
        return est;
      }

    est.solve          = fres.method;
    est.subspace_steps = fres.subspace_steps;
    if (!fres.subspace_converged)
      pcout << subspace_warning(fres.subspace_steps);
    est.floor =
      modal_noise_floor(res,
                        fres,
                        parameters.modes.tolerance,
                        parameters.error_estimate.modes_by_subspace_iteration);
    per_mode_estimates(res, fres, parameters.modes.lumped_mass, est);
    const unsigned int n = res.eigenvalues.size();
    // the cell indicator of the target mode
    const int m = cy.indicator_mode;
    if (m >= 0 && m < int(n) && m < int(fres.eigenvalues.size()) &&
        !std::isnan(est.frequency[m]))
      cy.error_indicator = mode_indicator(
        *cy.system, res, *fine.system, fres, m, parameters.modes.lumped_mass);
    est.available     = true;
    est.enriched_dofs = fine.system->dof_map.n_dofs();
    est.time          = wall.wall_time();
    add_enriched_solve(fres, est, je);
    cy.json["modal_error_estimate"] = je;
    return est;
  }
} // namespace meshtie
