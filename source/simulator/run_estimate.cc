#include <deal.II/base/timer.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/output/error_estimate.h>
#include <meshtie/output/exact_solution.h>
#include <meshtie/output/postprocess.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/rigid_modes.h>

#include "cycle.h"

#include <cmath>
#include <iomanip>
#include <sstream>

// The static analysis' estimate of its own discretisation error: the scene
// again with every order raised by one (p-hierarchical), the differences in
// the energy norm and in the quantities the run reports, and, where an exact
// answer is known, how honest the estimate is (its effectivity).
namespace meshtie
{
  namespace
  {
    /** Quantities whose estimate and true error are compared (effectivity). */
    struct Effectivity
    {
      std::string name;
      double      estimate, error;
    };
  } // namespace

  std::vector<Vector<float>>
  Simulator::estimate_static_error(Cycle &                                                        cy,
                                   const StaticResults &                                          res,
                                   const std::vector<LinearAlgebra::distributed::Vector<double>> &u)
  {
    using Method = ErrorEstimateParameters::Method;
    if (parameters.error_estimate.method == Method::none)
      return {};
    const auto &         bodies = cy.bodies;
    const ElasticSystem &system = *cy.system;
    Json                 je;
    je["method"] = "p-hierarchical";
    for (const auto &body : bodies)
      if (body->parameters.fe_degree >= 8)
        {
          // (an explicit 'p-hierarchical' with p = 8 is refused when the file is read)
          pcout << "Error estimate: none (body " << body->parameters.name
                << " has p = 8, the highest order; the p-hierarchical estimate needs p + 1)\n";
          je["method"] = "none";
          je["reason"] = "a body has p = 8, the highest order";
          cy.json["error_estimate"] = je;
          return {};
        }

    // ---- the scene at p + 1, quietly (its lines, warnings and figures are
    // the enriched scene's, not the user's)
    Timer                                                   wall(comm, true);
    Cycle                                                   fine(cy.index, comm);
    std::vector<LinearAlgebra::distributed::Vector<double>> u_fine(bodies.size());
    StaticResults                                           fres;
    std::string                                             failure;
    const bool                                              talk   = pcout.is_active();
    const double                                            volume = volume_deviation;
    const unsigned int                                      digits = default_digits();
    fine.degree_increment                                           = 1;
    pcout.set_condition(false);
    try
      {
        build_bodies(fine);
        build_system(fine);
        build_ties(fine);
        check_supports(fine);
        assemble_system(fine);
        TrilinosWrappers::MPI::Vector solution;
        solve_static(*fine.system, parameters.solver, solution);
        for (unsigned int b = 0; b < bodies.size(); ++b)
          fine.system->extract_body_vector(solution, b, u_fine[b]);
        fres = evaluate_static(*fine.system,
                               u_fine,
                               fine.ties->lines,
                               parameters.verification,
                               parameters.verification_frame(),
                               parameters.output.probe_points);
      }
    catch (const std::exception &e)
      {
        failure = e.what();
      }
    pcout.set_condition(talk);
    volume_deviation = volume;
    default_digits() = digits;
    if (!failure.empty())
      {
        if (parameters.error_estimate.method == Method::p_hierarchical)
          throw ComputationError("the p-hierarchical error estimate ('Method = p-hierarchical' "
                                 "in subsection Error estimate) could not solve the scene at "
                                 "p + 1: " + failure);
        pcout << "Warning: no error estimate: the scene at p + 1 (the p-hierarchical estimate) "
                 "failed: "
              << failure << '\n';
        je["method"] = "none";
        je["reason"] = failure;
        cy.json["error_estimate"] = je;
        return {};
      }
    const EnergyDifference d = energy_difference(system, u, *fine.system, u_fine);
    wall.stop();
    const unsigned long long fine_dofs = fine.system->dof_map.n_dofs();

    // ---- what it says. Relative figures below the solve's accuracy are
    // its noise: printed as a bound
    // (100 x the accuracy of the solve, at least 1e-8, rounded up to a power
    // of ten so that the bound prints alike on every machine)
    const double floor =
      std::pow(10., std::ceil(std::log10(std::max(1e-8, 100 * cy.solution_accuracy)) - 1e-9));
    const double relative = d.energy_norm > 0 ? d.energy / d.energy_norm : 0.;
    pcout << "Error estimate (p-hierarchical, every order + 1 on the same meshes"
          << (parameters.test_mode ? std::string() :
                                     ", " + std::to_string(fine_dofs) + " DoFs, " +
                                       num(wall.wall_time(), 3) + " s")
          << "): relative energy " << num_or_below(relative, floor, 3) << '\n';
    je["enriched_dofs"]   = fine_dofs;
    je["time_s"]          = wall.wall_time();
    je["relative_energy"] = relative;
    je["energy"]          = d.energy;
    if (bodies.size() > 1)
      {
        pcout << "Error estimate per body (relative to the whole scene's norm):";
        Json jb = Json::object();
        for (unsigned int b = 0; b < bodies.size(); ++b)
          {
            const double r = d.energy_norm > 0 ? d.body_energy[b] / d.energy_norm : 0.;
            pcout << (b > 0 ? ";" : "") << ' ' << bodies[b]->parameters.name << ' '
                  << num_or_below(r, floor, 3);
            jb[bodies[b]->parameters.name] = r;
          }
        pcout << '\n';
        je["per_body"] = jb;
      }
    const double se_estimate = fres.strain_energy - res.strain_energy;
    const double se_relative = fres.strain_energy > 0 ? std::abs(se_estimate) / fres.strain_energy : 0.;
    pcout << "Error estimate of the strain energy: relative " << num_or_below(se_relative, floor, 3)
          << '\n';
    je["strain_energy_relative"] = se_relative;

    // probes: the estimate and, where a reference or an exact field is
    // known, the true error
    std::unique_ptr<ExactSolution> exact;
    if (!parameters.verification.exact_displacement.empty())
      exact = std::make_unique<ExactSolution>(parameters.verification.exact_displacement,
                                              parameters.verification_frame(),
                                              2 * assembly_extent(system).second);
    std::vector<Effectivity> effectivity;
    if (res.has_exact)
      effectivity.push_back({"energy", d.energy, res.energy_error});
    Json jp = Json::array();
    for (unsigned int i = 0; i < res.probes.size(); ++i)
      {
        const ProbeValue &pv = res.probes[i], &fv = fres.probes[i];
        if (!pv.found || !fv.found)
          continue;
        const double est = (fv.displacement - pv.displacement).norm();
        const double r   = fv.displacement.norm() > 0 ? est / fv.displacement.norm() : 0.;
        pcout << "Error estimate of probe " << vec(pv.point) << ": relative " << num_or_below(r, floor, 3)
              << '\n';
        Json j;
        j["point"]    = json_vec(pv.point);
        j["relative"] = r;
        j["absolute"] = est;
        jp.push_back(j);
        // the true error, where the answer is known: the exact field, or a
        // reference that is an accurate answer of this problem (not beam
        // theory) and far enough from the solution
        const double accuracy = parameters.verification.reference_accuracy;
        if (exact)
          {
            std::vector<Tensor<1, 3>> v(1);
            std::vector<Tensor<2, 3>> g(1);
            exact->evaluate({pv.point}, v, g);
            effectivity.push_back({"probe " + vec(pv.point), est, (pv.displacement - v[0]).norm()});
          }
        else if (!parameters.verification.probe_references.empty() && accuracy > 0)
          {
            const Tensor<1, 3> &reference = parameters.verification.probe_references[i];
            const double        error     = (pv.displacement - reference).norm();
            if (error > 10 * accuracy * reference.norm())
              effectivity.push_back({"probe " + vec(pv.point), est, error});
          }
      }
    if (!res.probes.empty())
      je["probes"] = jp;
    Json jr = Json::array();
    for (unsigned int i = 0; i < res.reactions.size() && i < fres.reactions.size(); ++i)
      {
        const ReactionForce &r = res.reactions[i], &f = fres.reactions[i];
        // relative to the reaction, or to 1 % of the loads where it nearly
        // vanishes (a symmetric support), whose relative change is noise
        const double         scale = std::max(f.force.norm(), 1e-2 * fres.force_scale);
        const double         rel   = scale > 0 ? (f.force - r.force).norm() / scale : 0.;
        pcout << "Error estimate of reaction " << bodies[r.body]->parameters.name << '/'
              << r.condition << ": relative " << num_or_below(rel, floor, 3) << '\n';
        Json j;
        j["body"]      = bodies[r.body]->parameters.name;
        j["condition"] = r.condition;
        j["relative"]  = rel;
        jr.push_back(j);
      }
    if (!res.reactions.empty())
      je["reactions"] = jr;

    // honesty, where the truth is known: estimate / true error (printed where
    // both are above the solve's noise)
    const double scale_u = std::max(res.max_displacement, 1e-300);
    Json         jeff    = Json::object();
    std::string  line;
    for (const auto &e : effectivity)
      {
        const double ref = e.name == "energy" ? std::max(d.energy_norm, 1e-300) : scale_u;
        if (!(e.error / ref > floor && e.estimate / ref > floor))
          continue;
        const double       index = e.estimate / e.error;
        std::ostringstream o;
        o << std::fixed << std::setprecision(2) << index;
        line += (line.empty() ? "" : ", ") + e.name + " " + o.str();
        jeff[e.name] = index;
      }
    const auto &range = parameters.verification.effectivity_range;
    std::string outside;
    for (const auto &e : effectivity)
      {
        const double ref = e.name == "energy" ? std::max(d.energy_norm, 1e-300) : scale_u;
        if (!range.empty() && e.error / ref > floor && e.estimate / ref > floor &&
            !(e.estimate / e.error >= range[0] && e.estimate / e.error <= range[1]))
          outside += "\n  " + e.name + ": " + num(e.estimate / e.error, 3);
      }
    if (!line.empty())
      {
        pcout << "Effectivity of the error estimate (estimate / true error): " << line
              << (range.empty() ? std::string() :
                                  " (checked: within [" + num(range[0]) + ", " + num(range[1]) + "])")
              << '\n';
        je["effectivity"] = jeff;
      }
    cy.json["error_estimate"] = je;
    if (!outside.empty())
      throw ComputationError("verification failed (subsection Verification): the effectivity "
                             "of the error estimate is outside 'Effectivity range' = [" +
                             num(range[0]) + ", " + num(range[1]) + "]:" + outside);
    return d.cell_energy;
  }
} // namespace meshtie
