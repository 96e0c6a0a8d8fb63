#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/output/postprocess.h>
#include <meshtie/scene/point_location.h>
#include <meshtie/solvers/static_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "cycle.h"

// The static results reported (log and summary.json) and judged: the
// bodies' stresses, the point forces, the balance of reactions and loads
// (explained or failed), the probes.
namespace meshtie
{
  Json
  Simulator::report_stresses(Cycle               &cy,
                             const StaticResults &res,
                             const StaticScales  &scales)
  {
    const auto &bodies  = cy.bodies;
    Json        jstress = Json::object();
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const BodyStress &bs = res.body_stress[b];
        // (a principal stress below 1e-2 of the von Mises maximum prints as 0:
        // its last digits would be the solver's round-off)
        const double principal_zero =
          std::max(scales.stress_zero, 1e-2 * bs.von_mises.value);
        const auto fig = [&](const StressExtreme &e, const double zero) {
          return std::abs(e.value) <= zero ?
                   std::string("0") :
                   num(e.value) + " at " + vec(e.point, 100 * scales.length);
        };
        pcout << "Stress in body " << bodies[b]->parameters.name
              << ": von Mises max "
              << (bs.von_mises.value <= scales.stress_zero ?
                    std::string("0 (round-off)") :
                    fig(bs.von_mises, scales.stress_zero))
              << "; principal max " << fig(bs.max_principal, principal_zero)
              << ", min " << fig(bs.min_principal, principal_zero) << '\n';
        Json j;
        j["von_mises_max"]    = bs.von_mises.value;
        j["von_mises_max_at"] = json_vec(bs.von_mises.point);
        j["max_principal"]    = bs.max_principal.value;
        j["max_principal_at"] = json_vec(bs.max_principal.point);
        j["min_principal"]    = bs.min_principal.value;
        j["min_principal_at"] = json_vec(bs.min_principal.point);
        if (!std::isnan(bs.exact_von_mises_max))
          {
            // both at round-off level (a rigid motion): nothing to compare,
            // and the point of the computed maximum is round-off too
            // (an exact stress at round-off level but a computed one above
            // it: the computed stress is all error, deviation 1)
            const bool exact_zero =
              bs.exact_von_mises_max <= scales.stress_zero;
            const bool both_zero =
              exact_zero && bs.von_mises.value <= scales.stress_zero;
            const double dev =
              both_zero  ? 0. :
              exact_zero ? 1. :
                           std::abs(bs.von_mises.value - bs.von_mises.exact) /
                             bs.exact_von_mises_max;
            if (both_zero)
              pcout << "  exact: 0 as well (round-off)\n";
            else if (exact_zero)
              pcout
                << "  exact: 0 (round-off): the computed stress is all error (relative deviation 1)\n";
            else
              pcout << "  exact at that point: von Mises "
                    << num(bs.von_mises.exact) << " (relative deviation "
                    << num_or_below(dev, 1e-8, 3)
                    << "); exact maximum over the same points "
                    << num(bs.exact_von_mises_max) << '\n';
            j["exact_von_mises_at_max"]  = bs.von_mises.exact;
            j["exact_von_mises_max"]     = bs.exact_von_mises_max;
            j["von_mises_max_deviation"] = dev;
            cy.von_mises_deviation = std::max(cy.von_mises_deviation, dev);
          }
        jstress[bodies[b]->parameters.name] = j;
      }
    return jstress;
  }

  Json
  Simulator::report_point_forces(const Cycle &cy)
  {
    const auto          &bodies = cy.bodies;
    const ElasticSystem &system = *cy.system;
    Json                 jpoint = Json::array();
    for (unsigned int k = 0; k < parameters.point_forces.size(); ++k)
      {
        const PointForce  &pf = parameters.point_forces[k];
        const std::string &name =
          bodies[system.point_force_bodies[k]]->parameters.name;
        // (the first 10 in the log, all in summary.json)
        if (k < 10)
          pcout << "Point force " << k + 1 << " at "
                << vec(pf.point, pf.point.norm()) << " on body " << name << ": "
                << vec(pf.force, pf.force.norm()) << '\n';
        else if (k == 10)
          pcout << "Point forces 11 to " << parameters.point_forces.size()
                << ": in summary.json\n";
        Json j;
        j["point"] = json_vec(pf.point);
        j["force"] = json_vec(pf.force);
        j["body"]  = name;
        jpoint.push_back(j);
      }
    if (!parameters.point_forces.empty() && cy.index == 0)
      pcout << "Warning: " << parameters.point_forces.size()
            << " point force(s): the exact displacement under a point force "
               "is infinite (the finer the mesh, the larger it gets), so the "
               "displacement and stress at the points and the energy error "
               "estimate measure the mesh there; the answer away from them "
               "converges (Saint-Venant). Spread a force over a face (a "
               "'force' boundary condition) for figures at the load.\n";
    return jpoint;
  }

  ForceBalance
  Simulator::measure_force_balance(const Cycle           &cy,
                                   const StaticResults   &res,
                                   const SolveStatistics &stats,
                                   const StaticScales    &scales) const
  {
    const auto          &bodies = cy.bodies;
    const ElasticSystem &system = *cy.system;
    // relative to the loads and reactions, or to 1e-6 of the
    // stiffness scale E max|u| L when both are at round-off level
    // (prescribed rigid motions)
    ForceBalance fb;
    const double balance_scale =
      std::max(res.force_scale, 1e-6 * scales.stiff_force);
    const double balance = fb.balance =
      balance_scale > 0 ? res.force_balance * res.force_scale / balance_scale :
                          0.;
    // the reactions are the residual of the unconstrained system with
    // the ties' share passed on, so they balance up to the solver's
    // accuracy: anything worse is a wrong answer, not a figure
    // (a nearly incompressible material carries epsilon lambda / (2 mu)
    // of round-off into the reactions: 3e-8 at nu = 0.49999999)
    double      &ratio    = fb.ratio;
    std::string &stiffest = fb.stiffest;
    for (const auto &body : bodies)
      if (body->material.lambda() / (2 * body->material.mu()) > ratio)
        {
          ratio    = body->material.lambda() / (2 * body->material.mu());
          stiffest = body->parameters.name;
        }
    // (a CG stopped on its energy target leaves a smooth error whose
    // residual entries add up instead of cancelling: the imbalance, a sum
    // of them, is then up to sqrt(DoFs) x the relative residual;
    // measured 370 x on a slender beam of 8967 DoFs)
    // (the imbalance is the sum of the residual's entries, f - K u a
    // fraction 'residual' of |f|: where the prescribed displacements
    // make |f| far larger than the balance's scale, a rigid motion
    // prescribed to a 21606-DoF scene at p = 3 with CG, the limit scales
    // with |f|: an imbalance of 9.6e-6 of 1e-6 E max|u| L from a
    // relative residual of 4.9e-11)
    const double residual = fb.residual =
      std::max(parameters.solver.tolerance, stats.relative_residual);
    const double f_ratio = fb.f_ratio =
      balance_scale > 0 ? std::max(1., stats.rhs_norm / balance_scale) : 1.;
    const double limit = fb.limit = std::max(
      {1e-8,
       100 * residual * f_ratio,
       cy.energy_stopped ?
         10 * std::sqrt(double(system.dof_map.n_dofs())) * residual * f_ratio :
         0.,
       1000 * std::numeric_limits<double>::epsilon() * ratio});
    // a prescribed rigid motion: no strain energy (as the log says it,
    // round-off below 1e-12 E max|u|^2 L), loads and reactions at
    // round-off, the balance measured against 1e-6 of E max|u| L (a
    // slender plate under a small load has a small force_scale too)
    const bool rigid_motion = fb.rigid_motion =
      res.force_scale < 1e-6 * scales.stiff_force && scales.no_strain;
    // (and then an imbalance above 1e-8 is the residual's, within the
    // limit)
    fb.rigid_noise = rigid_motion && balance > 1e-8 && balance <= limit;
    // and it passes the solver's residual on to the reactions amplified
    // by up to lambda / (2 mu) (measured: AMG-GMRES to 4e-12 at nu =
    // 0.49999999 balances to 1e-5): explained, not failed
    fb.incompressible_share =
      !(balance <= limit) && ratio > 1e3 && balance <= 100 * residual * ratio;
    return fb;
  }

  void
  Simulator::print_force_balance(const Cycle           &cy,
                                 const ForceBalance    &fb,
                                 const SolveStatistics &stats)
  {
    const double balance = fb.balance, limit = fb.limit, f_ratio = fb.f_ratio;
    const bool   rigid_noise        = fb.rigid_noise,
               incompressible_share = fb.incompressible_share;
    // at the round-off floor the imbalance is round-off too: a bound
    // (at the round-off floor in test mode the figure is round-off:
    // say that it was checked against the floor, not its digits)
    if (stats.at_roundoff_floor && parameters.test_mode && balance <= limit)
      pcout
        << "Force balance (relative) = within 100 x the relative residual\n";
    else if (cy.energy_stopped && parameters.test_mode && balance > 1e-8 &&
             balance <= limit)
      pcout
        << "Force balance (relative) = within the accuracy of the solve (its energy "
           "target)\n";
    else if (rigid_noise)
      {
        // a prescribed rigid motion: no loads, no reactions, their
        // round-off measured against E max|u| L / 1e6 (the check above
        // with the limit from the residual of the prescribed
        // displacements' right-hand side, f_ratio x that scale)
        pcout
          << "Force balance (relative) = "
          << (parameters.test_mode ?
                std::string("within the solve's residual") :
                num(balance, 2) + " of 1e-6 E max|u| L, the solve's "
                                  "residual")
          << " (no loads and no reactions: a prescribed rigid motion, whose "
             "displacements make the right-hand side"
          << (parameters.test_mode ? std::string(" far") :
                                     " " + num(f_ratio, 2) + " x")
          << " larger than that scale)\n";
      }
    else if (incompressible_share && parameters.test_mode)
      pcout
        << "Force balance (relative) = within 100 x the relative residual x lambda / (2 mu)\n";
    else
      pcout << "Force balance (relative) = " << num_or_below(balance, 1e-8, 2)
            << '\n';
  }

  void
  Simulator::judge_force_balance(Cycle               &cy,
                                 const ForceBalance  &fb,
                                 const StaticResults &res,
                                 const StaticScales  &scales,
                                 Json                &jr)
  {
    const auto  &bodies  = cy.bodies;
    const double balance = fb.balance, limit = fb.limit, ratio = fb.ratio,
                 residual   = fb.residual;
    const bool rigid_motion = fb.rigid_motion, rigid_noise = fb.rigid_noise,
               incompressible_share = fb.incompressible_share;
    const std::string &stiffest     = fb.stiffest;
    jr["force_balance_relative"]    = balance;
    // (and the reactions, and estimates of them, are known only to that)
    if (rigid_noise)
      {
        cy.reaction_accuracy        = balance;
        cy.reaction_accuracy_reason = "a prescribed rigid motion";
      }
    else if (incompressible_share)
      {
        cy.reaction_accuracy        = balance;
        cy.reaction_accuracy_reason = "nearly incompressible body";
        pcout
          << "Warning: the reactions balance the applied loads only to "
          << (parameters.test_mode ? std::string("more than 1e-8") :
                                     num(balance, 2))
          << " (relative): body " << stiffest
          << " is nearly incompressible (lambda / "
          << "(2 mu) = " << num(ratio, 2)
          << "), which passes the solver's relative "
          << "residual on to the reactions amplified by up to that much. The "
             "displacements are as accurate as the residual says; for reactions "
             "to 1e-8 lower 'Tolerance' in subsection Solver by that factor, or use "
             "'Type = direct'.\n";
      }
    else if (balance > 1e-6 && balance <= limit && !rigid_motion)
      {
        // passed only because the solve stopped with a large residual
        // (on its energy target: cells far smaller than their
        // neighbours keep a residual that costs no energy): the check
        // passed is a bound this loose, so say so
        cy.reaction_accuracy        = balance;
        cy.reaction_accuracy_reason = "the solve's residual";
        // (test mode: bounds, not the digits of round-off and residuals)
        pcout
          << "Warning: the reactions balance the applied loads only to "
          << (parameters.test_mode ? std::string("more than 1e-6") :
                                     num(balance, 2))
          << " (relative): the solve stopped with a relative residual "
          << (parameters.test_mode ? std::string("that large") :
                                     "of " + num(residual, 2))
          << (cy.energy_stopped ?
                " on its energy target (the displacements are that "
                "accurate)" :
                "")
          << ", and the reactions are sums of residual entries. Cells much smaller "
             "than their neighbours (a steep 'Grading', tiny cells in a mesh) keep "
             "such residuals; for reactions to 1e-8 lower 'Tolerance' in "
             "subsection Solver, or use 'Type = direct'.\n";
      }
    else if (!(balance <= limit))
      {
        std::ostringstream o;
        o << "the reactions do not balance the applied loads: relative imbalance "
          << num(balance, 3) << " (limit " << limit << "). Applied force "
          << vec(res.applied_force, scales.force_scale) << "; reactions:";
        for (const auto &rf : res.reactions)
          o << "\n  " << bodies[rf.body]->parameters.name << "/" << rf.condition
            << " = " << vec(rf.force, scales.force_scale);
        o << "\nThe solve reached its tolerance, so a support or tie carries force "
             "that the reactions miss: please report this scene.";
        throw ComputationError(o.str());
      }
  }

  Json
  Simulator::report_probes(const Cycle         &cy,
                           const StaticResults &res,
                           const StaticScales  &scales)
  {
    const auto &bodies  = cy.bodies;
    Json        jprobes = Json::array();
    for (const auto &pv : res.probes)
      {
        Json j;
        j["point"] = json_vec(pv.point);
        if (pv.found)
          {
            // components below 100 x the solver's tolerance of the largest
            // displacement are the solve's round-off: printed as 0
            const double zero_below =
              100 * std::max(cy.solve_accuracy, 1e-12) * res.max_displacement;
            pcout << "Probe " << vec(pv.point) << " in body "
                  << bodies[pv.body]->parameters.name
                  << ": u = " << vec(pv.displacement, zero_below / 1e-10);
            // (a point typed with a few digits off a surface is taken on it)
            if (pv.distance > 1e-9 * scales.length)
              pcout << " (taken on the body's surface, " << num(pv.distance, 2)
                    << " outside)";
            pcout << '\n';
            // (components below 1e-2 of the stress there print as 0: their
            // last digits would be the solver's round-off; and below the
            // stress round-off of the scene, as the bodies' principal
            // stresses: a prescribed rigid motion printed 3.2e-10 on one
            // rank and 3.23e-10 on two)
            const double s_zero =
              std::max(scales.stress_zero, 1e-2 * pv.von_mises);
            pcout << "Probe " << vec(pv.point) << " stress: von Mises "
                  << (pv.von_mises <= scales.stress_zero ?
                        std::string("0 (round-off)") :
                        num(pv.von_mises))
                  << "; xx yy zz = "
                  << vec(Tensor<1, 3>(
                           {pv.stress[0][0], pv.stress[1][1], pv.stress[2][2]}),
                         s_zero / 1e-10)
                  << "; xy xz yz = "
                  << vec(Tensor<1, 3>(
                           {pv.stress[0][1], pv.stress[0][2], pv.stress[1][2]}),
                         s_zero / 1e-10)
                  << '\n';
            j["body"]                     = bodies[pv.body]->parameters.name;
            j["displacement"]             = json_vec(pv.displacement);
            j["stress_xx_yy_zz_xy_xz_yz"] = Json::array();
            for (const double s : {pv.stress[0][0],
                                   pv.stress[1][1],
                                   pv.stress[2][2],
                                   pv.stress[0][1],
                                   pv.stress[0][2],
                                   pv.stress[1][2]})
              j["stress_xx_yy_zz_xy_xz_yz"].push_back(s);
            j["von_mises"] = pv.von_mises;
            if (pv.distance > 0)
              j["outside_by"] = pv.distance;
          }
        else
          {
            pcout
              << "Warning: probe " << vec(pv.point)
              << " lies outside every body: the "
              << "nearest is body " << bodies[pv.nearest_body]->parameters.name
              << ", about " << num(pv.distance, 2) << " away (a point within "
              << point_tolerance
              << " of a cell's size of a body is taken on it). No value for this probe; "
                 "check its coordinates (scene coordinates, after any Transform).\n";
            j["outside"]      = true;
            j["nearest_body"] = bodies[pv.nearest_body]->parameters.name;
            j["distance"]     = pv.distance;
          }
        jprobes.push_back(j);
      }
    return jprobes;
  }
} // namespace meshtie
