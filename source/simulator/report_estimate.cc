#include <meshtie/base/exceptions.h>
#include <meshtie/base/exit_status.h>
#include <meshtie/base/format.h>
#include <meshtie/output/exact_solution.h>
#include <meshtie/output/postprocess.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "cycle.h"

// The static error estimate reported (log and summary.json): the energy of
// the whole scene and of each body, the strain energy, the probes and the
// reactions, and the estimate's effectivity where an exact answer is known
// (checked against 'Effectivity range').
namespace meshtie
{
  std::string
  EstimateScales::figure(const double x, const double bound) const
  {
    if (std::abs(x) < bound && test_mode && accuracy > tolerance &&
        !energy_stopped)
      return "below the solve's accuracy (round-off floor)";
    return num_or_below(x, bound, 3);
  }

  void
  Simulator::report_energy_estimates(Cycle                 &cy,
                                     const StaticResults   &res,
                                     const Cycle::Enriched &enriched,
                                     const EstimateScales  &scales,
                                     const double           estimate_time,
                                     Json                  &je)
  {
    const auto              &bodies = cy.bodies;
    const EnergyDifference  &d      = enriched.difference;
    const StaticResults     &fres   = enriched.fres;
    const unsigned long long fine_dofs =
      enriched.cycle->system->dof_map.n_dofs();
    const double relative =
      scales.energy_ref > 0 ? d.energy / scales.energy_ref : 0.;
    pcout
      << "Error estimate (p-hierarchical, every order + 1 on the same meshes"
      << (parameters.test_mode ? std::string() :
                                 ", " + std::to_string(fine_dofs) + " DoFs, " +
                                   num(estimate_time, 3) + " s")
      << "): relative energy " << scales.figure(relative, scales.floor) << '\n';
    StaticEstimate &est = cy.estimate;
    est.available       = true;
    est.energy          = relative;
    est.energy_floor    = scales.floor;
    est.enriched_dofs   = fine_dofs;
    est.time            = estimate_time;
    est.probes.assign(res.probes.size(),
                      std::numeric_limits<double>::quiet_NaN());
    est.probe_value.assign(res.probes.size(), Tensor<1, 3>());
    est.probe_fine.assign(res.probes.size(), Tensor<1, 3>());
    est.probe_exact.assign(res.probes.size(), Tensor<1, 3>());
    est.probe_known.assign(res.probes.size(), false);
    est.strain_energy_value = res.strain_energy;
    est.strain_energy_fine  = fres.strain_energy;
    je["enriched_dofs"]     = fine_dofs;
    je["time_s"]            = estimate_time;
    je["relative_energy"]   = relative;
    je["energy"]            = d.energy;
    if (bodies.size() > 1)
      {
        pcout
          << "Error estimate per body (relative to the whole scene's norm):";
        Json jb = Json::object();
        for (unsigned int b = 0; b < bodies.size(); ++b)
          {
            const double r =
              scales.energy_ref > 0 ? d.body_energy[b] / scales.energy_ref : 0.;
            pcout << (b > 0 ? ";" : "") << ' ' << bodies[b]->parameters.name
                  << ' ' << scales.figure(r, scales.floor);
            jb[bodies[b]->parameters.name] = r;
          }
        pcout << '\n';
        je["per_body"] = jb;
      }
    const double se_estimate = fres.strain_energy - res.strain_energy;
    // (the floor only for a strain-free field: 1e-6 of the energy of a strain
    // |u| / L, which a rigid motion inflates)
    const double se_scale    = 0.5 * scales.strain_unit * scales.strain_unit;
    const double se_ref      = fres.strain_energy > 1e-12 * se_scale ?
                                 fres.strain_energy :
                                 std::max(fres.strain_energy, 1e-6 * se_scale);
    const double se_relative = se_ref > 0 ? std::abs(se_estimate) / se_ref : 0.;
    pcout << "Error estimate of the strain energy: relative "
          << scales.figure(se_relative, scales.floor) << '\n';
    je["strain_energy_relative"] = se_relative;
    est.strain_energy            = se_relative;
  }

  void
  Simulator::report_probe_estimates(Cycle                    &cy,
                                    const StaticResults      &res,
                                    const StaticResults      &fres,
                                    const EstimateScales     &scales,
                                    std::vector<Effectivity> &effectivity,
                                    Json                     &je)
  {
    // the estimate and, where a reference or an exact field is known, the
    // true error
    std::unique_ptr<ExactSolution> exact;
    if (!parameters.verification.exact_displacement.empty())
      exact = std::make_unique<ExactSolution>(
        parameters.verification.exact_displacement,
        parameters.verification_frame(),
        scales.length);
    Json jp = Json::array();
    for (unsigned int i = 0; i < res.probes.size(); ++i)
      {
        const ProbeValue &pv = res.probes[i], &fv = fres.probes[i];
        if (!pv.found || !fv.found)
          continue;
        const double est = (fv.displacement - pv.displacement).norm();
        const double ref =
          std::max(fv.displacement.norm(), 1e-3 * scales.u_max);
        const double r = ref > 0 ? est / ref : 0.;
        pcout << "Error estimate of probe " << vec(pv.point) << ": relative "
              << scales.figure(r, scales.floor) << '\n';
        cy.estimate.probes[i]      = r;
        cy.estimate.probe_value[i] = pv.displacement;
        cy.estimate.probe_fine[i]  = fv.displacement;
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
            cy.estimate.probe_exact[i] = v[0];
            cy.estimate.probe_known[i] = true;
            effectivity.push_back(
              {"probe " + vec(pv.point), est, (pv.displacement - v[0]).norm()});
          }
        else if (!parameters.verification.probe_references.empty() &&
                 accuracy > 0)
          {
            const Tensor<1, 3> &reference =
              parameters.verification.probe_references[i];
            const double error = (pv.displacement - reference).norm();
            if (error > 10 * accuracy * reference.norm())
              effectivity.push_back({"probe " + vec(pv.point), est, error});
          }
      }
    if (!res.probes.empty())
      je["probes"] = jp;
  }

  void
  Simulator::report_reaction_estimates(Cycle                &cy,
                                       const StaticResults  &res,
                                       const StaticResults  &fres,
                                       const EstimateScales &scales,
                                       Json                 &je)
  {
    const auto     &bodies = cy.bodies;
    StaticEstimate &est    = cy.estimate;
    Json            jr     = Json::array();
    for (unsigned int i = 0;
         i < res.reactions.size() && i < fres.reactions.size();
         ++i)
      {
        const ReactionForce &r = res.reactions[i], &f = fres.reactions[i];
        // relative to the reaction, or to 1 % of the loads where it nearly
        // vanishes (a symmetric support), whose relative change is noise
        // (and to 1e-6 of the stiffness scale E max|u| L where the loads and
        // reactions are themselves round-off: a prescribed rigid motion)
        const double scale = std::max(
          {f.force.norm(), 1e-2 * fres.force_scale, 1e-6 * scales.stiff_force});
        const double rel = scale > 0 ? (f.force - r.force).norm() / scale : 0.;
        // (the reactions' floor is the measured imbalance: its digits change
        // with the ranks, so in test mode a bound without them)
        pcout << "Error estimate of reaction "
              << bodies[r.body]->parameters.name << '/' << r.condition
              << ": relative "
              << (cy.reaction_accuracy > 0 && rel < scales.reaction_floor &&
                      parameters.test_mode ?
                    "below the reactions' accuracy (" +
                      cy.reaction_accuracy_reason + ")" :
                    scales.figure(rel, scales.reaction_floor))
              << '\n';
        est.reaction_names.push_back(bodies[r.body]->parameters.name + "/" +
                                     r.condition);
        est.reactions.push_back(rel);
        est.reaction_value.push_back(r.force);
        est.reaction_fine.push_back(f.force);
        Json j;
        j["body"]      = bodies[r.body]->parameters.name;
        j["condition"] = r.condition;
        j["relative"]  = rel;
        jr.push_back(j);
      }
    if (!res.reactions.empty())
      je["reactions"] = jr;
  }

  void
  Simulator::report_effectivity(Cycle                          &cy,
                                const StaticResults            &res,
                                const std::vector<Effectivity> &effectivity,
                                const EstimateScales           &scales,
                                Json                           &je)
  {
    // estimate / true error, printed where both are above the solve's noise
    const double scale_u  = std::max(res.max_displacement, 1e-300);
    const auto   resolved = [&](const Effectivity &e) {
      const double ref =
        e.name == "energy" ? std::max(scales.energy_ref, 1e-300) : scale_u;
      return e.error / ref > scales.floor && e.estimate / ref > scales.floor;
    };
    Json        jeff = Json::object();
    std::string line;
    for (const auto &e : effectivity)
      {
        if (!resolved(e))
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
      if (!range.empty() && resolved(e) &&
          !(e.estimate / e.error >= range[0] &&
            e.estimate / e.error <= range[1]))
        outside += "\n  " + e.name + ": " + num(e.estimate / e.error, 3);
    if (!line.empty())
      {
        pcout << "Effectivity of the error estimate (estimate / true error): "
              << line
              << (range.empty() ? std::string() :
                                  " (checked: within [" + num(range[0]) + ", " +
                                    num(range[1]) + "])")
              << '\n';
        je["effectivity"] = jeff;
      }
    cy.json["error_estimate"] = je;
    if (!outside.empty())
      throw VerificationError(
        "verification failed (subsection Verification): the effectivity "
        "of the error estimate is outside 'Effectivity range' = [" +
        num(range[0]) + ", " + num(range[1]) + "]:" + outside);
  }
} // namespace meshtie
