#include <deal.II/base/mpi.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/exit_status.h>
#include <meshtie/base/format.h>
#include <meshtie/output/exact_solution.h>
#include <meshtie/output/field_output.h>
#include <meshtie/output/output_folder.h>
#include <meshtie/output/postprocess.h>
#include <meshtie/output/tie_diagnostics.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/matrix_free_operator.h>
#include <meshtie/system/rigid_modes.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "cycle.h"

// The static phases of a cycle: solve, results (reactions and their
// balance, probes), how well the ties held, errors against an exact
// solution, graphics and cost.
namespace meshtie
{
  void
  Simulator::solve_static_system(Cycle                         &cy,
                                 TrilinosWrappers::MPI::Vector &solution,
                                 SolveStatistics               &stats)
  {
    const ElasticSystem &system = *cy.system;
    Json                &c      = cy.json;
    Json                &phases = cy.phases;
    Timer               &timer  = cy.timer;
    if (!parameters.test_mode)
      pcout << "Solving the static system ("
            << (parameters.solver.type == SolverParameters::Type::direct ?
                  "direct" :
                cy.system->matrix_free ? "matrix-free CG" :
                                         "AMG-CG")
            << ") ..." << std::endl;
    const bool automatic = automatic_algebraic_error(cy);
    {
      TimerOutput::Scope scope(timer_output, "Solve static");
      if (automatic)
        solve_to_estimate(cy, solution, stats);
      else
        {
          // a direct solve keeps its factorization for the error estimate's
          // solve at p + 1 (its coarse level: estimate_static_error())
          unsigned int max_degree = 0;
          for (const auto &body : cy.bodies)
            max_degree = std::max(max_degree, body->parameters.fe_degree);
          const bool keep =
            parameters.solver.type == SolverParameters::Type::direct &&
            !system.any_mixed() &&
            parameters.error_estimate.method !=
              ErrorEstimateParameters::Method::none &&
            max_degree < 8;
          stats = solve_static(system,
                               parameters.solver,
                               solution,
                               nullptr,
                               nullptr,
                               keep ? &cy.factorization : nullptr);
          // (a solve at the round-off floor of f - K u: the scene at p + 1
          // factorized as well, the noise of both solves alike; the thin
          // plate of aspect 100 at p = 3 gave an estimate of 0.0104 with the
          // two levels, one just above its noise floor of 0.01)
          if (stats.at_roundoff_floor)
            cy.factorization.reset();
          cy.solve_accuracy  = parameters.solver.tolerance;
          cy.algebraic_error = stats.algebraic_error;
        }
      cy.iterative_solve = stats.iterative;
    }
    // (with the automatic tolerance this includes the solves of the
    // estimate's enriched scene: its line in the log gives their time)
    end_phase(phases, "Solve static", timer);
    // (with the automatic tolerance, CG stopped on its energy target)
    const std::string held =
      cy.energy_stopped ?
        " (held below 1/20 of the smallest estimated discretisation error: " +
          cy.algebraic_target_reason + ")" :
        std::string();
    {
      const unsigned int bound = parameters.verification.max_solver_iterations;
      pcout << "Solver: " << stats.method;
      if (parameters.test_mode)
        {
          // counts and residuals change with the processor: print what
          // the run checked, not the digits
          if (stats.iterations > 0 && bound > 0)
            pcout << ", iterations within " << bound;
          if (cy.energy_stopped)
            pcout << ", algebraic error (energy, estimated) below "
                  << num(cy.solve_accuracy, 2) << held << '\n';
          else if (stats.at_roundoff_floor)
            pcout << ", relative residual at the round-off floor of f - K u\n";
          else
            pcout << ", relative residual below "
                  << num(parameters.solver.tolerance) << '\n';
        }
      else
        {
          if (stats.iterations > 0)
            pcout << ", " << stats.iterations << " iterations";
          if (stats.coarse_dofs > 0)
            pcout << ", " << stats.coarse_dofs
                  << " coarse DoFs, Chebyshev degree " << stats.smoother_degree;
          if (stats.refinement_steps > 0)
            pcout << ", " << stats.refinement_steps
                  << (stats.iterative ? " restarts on the true residual" :
                                        " steps of iterative refinement");
          pcout << ", relative residual "
                << num_or_below(stats.relative_residual, 1e-12, 2);
          if (stats.algebraic_error >= 0)
            pcout << ", algebraic error (energy, estimated) "
                  << num_or_below(stats.algebraic_error, 1e-12, 2) << held;
          pcout << '\n';
        }
      default_digits() = 7;
      if (stats.at_roundoff_floor && parameters.test_mode)
        {
          // the figures are accurate to about the residual's digits
          default_digits() = static_cast<unsigned int>(std::min(
            7.,
            std::max(3.,
                     std::floor(-std::log10(stats.relative_residual)) - 1)));
          pcout << "Figures below print with " << default_digits()
                << " significant digits (the accuracy the solve reached)\n";
        }
      // (the automatic tolerance asks for no residual: the floor is no fault)
      if (stats.at_roundoff_floor && !parameters.solver.automatic_tolerance)
        pcout
          << "Warning: the relative residual "
          << (parameters.test_mode ? std::string("") :
                                     num(stats.relative_residual, 2) + " ")
          << "stays above 'Tolerance' = " << parameters.solver.tolerance
          << " because evaluating f - K u in double precision loses that much: the "
             "terms |K||u| are "
          << (parameters.test_mode ?
                std::string("far") :
                num(stats.roundoff_floor / 1e-14, 2) + " times")
          << " larger than f (a badly conditioned stiffness matrix: thin parts, "
             "stiffness contrasts). The solution is as accurate as the matrix allows.\n";
      if (bound > 0 && stats.iterations > bound)
        throw VerificationError(
          "verification failed (subsection Verification): the static solver needed " +
          std::to_string(stats.iterations) +
          " iterations, more than 'Maximum solver "
          "iterations' = " +
          std::to_string(bound) + ".");
    }
    {
      Json js;
      js["method"]            = stats.method;
      js["iterations"]        = stats.iterations;
      js["relative_residual"] = stats.relative_residual;
      js["refinement_steps"]  = stats.refinement_steps;
      if (stats.algebraic_error >= 0)
        js["algebraic_error_energy"] = stats.algebraic_error;
      if (parameters.solver.automatic_tolerance)
        {
          js["tolerance"] = "automatic";
          if (cy.energy_stopped)
            {
              js["energy_target"]        = cy.solve_accuracy;
              js["energy_target_reason"] = cy.algebraic_target_reason;
            }
        }
      else
        js["tolerance"] = parameters.solver.tolerance;
      js["setup_time_s"] = stats.setup_time;
      if (stats.low_order_refined_time > 0)
        js["low_order_refined_assembly_s"] = stats.low_order_refined_time;
      js["solve_time_s"] = stats.solve_time;
      js["spmv_time_s"]  = stats.spmv_time;
      if (stats.iterations > 0 && stats.spmv_time > 0)
        js["cg_iteration_in_spmv"] =
          stats.solve_time / stats.iterations / stats.spmv_time;
      if (stats.aggregation_threshold > 0)
        js["aggregation_threshold"] = stats.aggregation_threshold;
      if (stats.coarse_dofs > 0)
        {
          js["multigrid_coarse_dofs"] =
            static_cast<unsigned long long>(stats.coarse_dofs);
          js["multigrid_smoother_degree"]      = stats.smoother_degree;
          js["multigrid_max_eigenvalue_DinvA"] = stats.max_eigenvalue;
        }
      c["solver"] = js;
    }
  }

  StaticResults
  Simulator::static_results(
    Cycle                                                   &cy,
    const TrilinosWrappers::MPI::Vector                     &solution,
    const SolveStatistics                                   &stats,
    std::vector<LinearAlgebra::distributed::Vector<double>> &u)
  {
    const auto          &bodies = cy.bodies;
    const ElasticSystem &system = *cy.system;
    const Ties          &ties   = *cy.ties;
    Json                &c      = cy.json;
    Json                &phases = cy.phases;
    Timer               &timer  = cy.timer;
    u.resize(bodies.size());
    StaticResults res;
    {
      TimerOutput::Scope scope(timer_output, "Postprocess");
      for (unsigned int b = 0; b < bodies.size(); ++b)
        system.extract_body_vector(solution, b, u[b]);
      // (evaluated already by the automatic tolerance for this solution)
      res = cy.enriched && cy.enriched->evaluated ?
              cy.enriched->res :
              evaluate_static(system,
                              u,
                              ties.lines,
                              parameters.verification,
                              parameters.verification_frame(),
                              parameters.output.probe_points);
      std::unique_ptr<ExactSolution> exact;
      if (!parameters.verification.exact_displacement.empty())
        exact = std::make_unique<ExactSolution>(
          parameters.verification.exact_displacement,
          parameters.verification_frame(),
          2 * assembly_extent(system).second);
      res.body_stress = stress_extremes(system, u, exact.get());
    }
    end_phase(phases, "Postprocess", timer);

    pcout << "Max |u| = " << num(res.max_displacement) << " in body "
          << bodies[res.max_body]->parameters.name << '\n';
    // stiffness scales: E max|u| L (force) and E max|u|^2 L (energy)
    double e_max = 0;
    for (const auto &body : bodies)
      e_max = std::max(e_max, body->material.youngs_modulus);
    const double length      = 2 * assembly_extent(system).second;
    const double stiff_force = e_max * res.max_displacement * length;
    const bool   no_strain =
      res.strain_energy < 1e-12 * stiff_force * res.max_displacement;
    if (no_strain)
      pcout << "Strain energy = 0 (below 1e-12 E max|u|^2 L: round-off)\n";
    else
      pcout << "Strain energy = " << num(res.strain_energy) << '\n';
    // stresses below 1e-8 of the stiffness scale E max|u| / L are round-off
    // (a rigid motion): printed as 0, without a position
    const double stress_scale =
      e_max * res.max_displacement / std::max(length, 1e-300);
    const double stress_zero = 1e-8 * stress_scale;
    Json         jstress     = Json::object();
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        const BodyStress &bs = res.body_stress[b];
        // (a principal stress below 1e-2 of the von Mises maximum prints as 0:
        // its last digits would be the solver's round-off)
        const double principal_zero =
          std::max(stress_zero, 1e-2 * bs.von_mises.value);
        const auto fig = [&](const StressExtreme &e, const double zero) {
          return std::abs(e.value) <= zero ?
                   std::string("0") :
                   num(e.value) + " at " + vec(e.point, 100 * length);
        };
        pcout << "Stress in body " << bodies[b]->parameters.name
              << ": von Mises max "
              << (bs.von_mises.value <= stress_zero ?
                    std::string("0 (round-off)") :
                    fig(bs.von_mises, stress_zero))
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
            const bool exact_zero = bs.exact_von_mises_max <= stress_zero;
            const bool both_zero =
              exact_zero && bs.von_mises.value <= stress_zero;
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
    const double force_scale = std::max(res.force_scale, stiff_force);
    pcout << "Applied force = " << vec(res.applied_force, force_scale) << '\n';
    Json jpoint = Json::array();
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
    // a reaction is known to about the relative residual times the loads:
    // below that it prints as 0 (vec() zeroes entries below 1e-10 of its scale)
    // (CG stopped on an energy target: forces are known to about that, far
    // better than its residual says: measured 1e-7 of the loads at a
    // relative residual of 7e-5 and an energy target of 1e-7)
    cy.force_accuracy =
      cy.energy_stopped ?
        10 * cy.solve_accuracy :
        10 * std::max(parameters.solver.tolerance, stats.relative_residual);
    const double reaction_scale =
      std::max(force_scale, cy.force_accuracy * res.force_scale / 1e-10);
    Json jr;
    jr["max_displacement"]      = res.max_displacement;
    jr["max_displacement_body"] = bodies[res.max_body]->parameters.name;
    jr["max_displacement_at"]   = json_vec(res.max_point);
    jr["strain_energy"]         = res.strain_energy;
    jr["applied_force"]         = json_vec(res.applied_force);
    if (!parameters.point_forces.empty())
      jr["point_forces"] = jpoint;
    Json jreact = Json::array();
    for (const auto &rf : res.reactions)
      {
        pcout << "Reaction " << bodies[rf.body]->parameters.name << "/"
              << rf.condition << " = " << vec(rf.force, reaction_scale) << '\n';
        Json j;
        j["body"]      = bodies[rf.body]->parameters.name;
        j["condition"] = rf.condition;
        j["force"]     = json_vec(rf.force);
        jreact.push_back(j);
      }
    jr["reactions"] = jreact;
    jr["stress"]    = jstress;
    if (!res.reactions.empty())
      {
        // relative to the loads and reactions, or to 1e-6 of the
        // stiffness scale E max|u| L when both are at round-off level
        // (prescribed rigid motions)
        const double balance_scale =
          std::max(res.force_scale, 1e-6 * stiff_force);
        const double balance =
          balance_scale > 0 ?
            res.force_balance * res.force_scale / balance_scale :
            0.;
        // the reactions are the residual of the unconstrained system with
        // the ties' share passed on, so they balance up to the solver's
        // accuracy: anything worse is a wrong answer, not a figure
        // (a nearly incompressible material carries epsilon lambda / (2 mu)
        // of round-off into the reactions: 3e-8 at nu = 0.49999999)
        double      ratio = 1;
        std::string stiffest;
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
        const double residual =
          std::max(parameters.solver.tolerance, stats.relative_residual);
        const double f_ratio =
          balance_scale > 0 ? std::max(1., stats.rhs_norm / balance_scale) : 1.;
        const double limit = std::max(
          {1e-8,
           100 * residual * f_ratio,
           cy.energy_stopped ? 10 * std::sqrt(double(system.dof_map.n_dofs())) *
                                 residual * f_ratio :
                               0.,
           1000 * std::numeric_limits<double>::epsilon() * ratio});
        // a prescribed rigid motion: no strain energy (as the log says it,
        // round-off below 1e-12 E max|u|^2 L), loads and reactions at
        // round-off, the balance measured against 1e-6 of E max|u| L (a
        // slender plate under a small load has a small force_scale too)
        const bool rigid_motion =
          res.force_scale < 1e-6 * stiff_force && no_strain;
        // (and then an imbalance above 1e-8 is the residual's, within the
        // limit)
        const bool rigid_noise =
          rigid_motion && balance > 1e-8 && balance <= limit;
        // and it passes the solver's residual on to the reactions amplified
        // by up to lambda / (2 mu) (measured: AMG-GMRES to 4e-12 at nu =
        // 0.49999999 balances to 1e-5): explained, not failed
        const bool incompressible_share = !(balance <= limit) && ratio > 1e3 &&
                                          balance <= 100 * residual * ratio;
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
          pcout << "Force balance (relative) = "
                << num_or_below(balance, 1e-8, 2) << '\n';
        jr["force_balance_relative"] = balance;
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
              << vec(res.applied_force, force_scale) << "; reactions:";
            for (const auto &rf : res.reactions)
              o << "\n  " << bodies[rf.body]->parameters.name << "/"
                << rf.condition << " = " << vec(rf.force, force_scale);
            o << "\nThe solve reached its tolerance, so a support or tie carries force "
                 "that the reactions miss: please report this scene.";
            throw ComputationError(o.str());
          }
      }
    Json jprobes = Json::array();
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
            if (pv.distance > 1e-9 * length)
              pcout << " (taken on the body's surface, " << num(pv.distance, 2)
                    << " outside)";
            pcout << '\n';
            // (components below 1e-2 of the stress there print as 0: their
            // last digits would be the solver's round-off; and below the
            // stress round-off of the scene, as the bodies' principal
            // stresses: a prescribed rigid motion printed 3.2e-10 on one
            // rank and 3.23e-10 on two)
            const double s_zero = std::max(stress_zero, 1e-2 * pv.von_mises);
            pcout << "Probe " << vec(pv.point) << " stress: von Mises "
                  << (pv.von_mises <= stress_zero ?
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
    jr["probes"] = jprobes;
    c["results"] = jr;
    return res;
  }

  Simulator::CycleRecord
  Simulator::static_record(Cycle &cy, const StaticResults &res)
  {
    Json       &c = cy.json;
    CycleRecord rec;
    rec.h                   = cy.h_max;
    rec.n_dofs              = cy.system->dof_map.n_dofs();
    rec.von_mises_deviation = cy.von_mises_deviation;
    rec.solve_accuracy      = cy.solve_accuracy;
    for (const auto &pv : res.probes)
      {
        rec.probes.push_back(pv.displacement);
        rec.probe_stress.push_back(pv.stress);
        rec.probe_found.push_back(pv.found);
      }
    if (res.has_exact)
      {
        rec.l2 = res.l2_norm > 0 ? res.l2_error / res.l2_norm : res.l2_error;
        // relative to the exact field's norms; a strain-free exact field
        // (evaluated analytically: its strain is exact zero or 1e-16 of
        // |u| / L) against 1e-3 of those of a strain |u| / L
        const double energy_ref =
          relative_error_reference(res.energy_norm, res.energy_scale, 1e-10);
        rec.energy =
          energy_ref > 0 ? res.energy_error / energy_ref : res.energy_error;
        const double stress_ref =
          relative_error_reference(res.stress_norm, res.stress_scale, 1e-10);
        rec.stress =
          stress_ref > 0 ? res.stress_error / stress_ref : res.stress_error;
        pcout << "Error vs exact: relative L2 = "
              << num_or_below(rec.l2, 1e-8, 4)
              << ", relative energy = " << num_or_below(rec.energy, 1e-8, 4)
              << ", relative stress L2 = " << num_or_below(rec.stress, 1e-8, 4)
              << '\n';
        Json je;
        if (res.body_l2_error.size() > 1)
          {
            // where the error lives: each body's share, relative to the
            // whole scene's norms (the squares add up to the totals)
            pcout
              << "Error vs exact per body (relative to the whole scene's norms):";
            Json jb = Json::object();
            for (unsigned int b = 0; b < res.body_l2_error.size(); ++b)
              {
                const double l2 = res.l2_norm > 0 ?
                                    res.body_l2_error[b] / res.l2_norm :
                                    res.body_l2_error[b];
                const double en = energy_ref > 0 ?
                                    res.body_energy_error[b] / energy_ref :
                                    res.body_energy_error[b];
                pcout << (b > 0 ? ";" : "") << ' '
                      << cy.system->bodies[b]->parameters.name << " L2 "
                      << num_or_below(l2, 1e-8, 4) << ", energy "
                      << num_or_below(en, 1e-8, 4);
                Json j;
                j["relative_l2"]                          = l2;
                j["relative_energy"]                      = en;
                jb[cy.system->bodies[b]->parameters.name] = j;
              }
            pcout << '\n';
            je["per_body"] = jb;
          }
        je["relative_l2"]        = rec.l2;
        je["relative_energy"]    = rec.energy;
        je["relative_stress_l2"] = rec.stress;
        je["h"]                  = rec.h;
        c["errors"]              = je;
      }
    return rec;
  }

  Simulator::CycleRecord
  Simulator::run_static(Cycle &cy)
  {
    const ElasticSystem          &system = *cy.system;
    Json                         &c      = cy.json;
    Json                         &phases = cy.phases;
    Timer                        &timer  = cy.timer;
    const unsigned int            cycle  = cy.index;
    TrilinosWrappers::MPI::Vector solution;
    SolveStatistics               stats;
    solve_static_system(cy, solution, stats);
    std::vector<LinearAlgebra::distributed::Vector<double>> u;
    const StaticResults     res      = static_results(cy, solution, stats, u);
    const InterfaceTraction traction = tie_results(cy, solution, u, res);
    const CycleRecord       rec      = static_record(cy, res);
    {
      TimerOutput::Scope scope(timer_output, "Error estimate");
      cy.error_indicator = estimate_static_error(cy, res, u);
    }
    if (cy.estimate.available)
      end_phase(phases, "Error estimate", timer);
    tie_verdicts(cy, traction);
    const std::vector<Vector<float>> &error_indicator = cy.error_indicator;
    // ---- graphics
    if (!parameters.test_mode &&
        (parameters.output.write_vtu || parameters.output.write_hdf5))
      {
        TimerOutput::Scope scope(timer_output, "Output");
        // listed before they are written (a killed run's files are known),
        // again after (a .pvtu's pieces)
        for (const auto &f :
             static_field_files(system, parameters.output, cycle, "static"))
          folder->record(f);
        const auto files =
          write_static_fields(system,
                              u,
                              *cy.ties,
                              traction,
                              parameters.output,
                              cycle,
                              "static",
                              std::numeric_limits<double>::lowest(),
                              error_indicator);
        Json jf = Json::array();
        for (const auto &f : files)
          {
            folder->record(f);
            jf.push_back(f);
          }
        // the interface traction at the tied slave nodes as a table
        const std::string csv =
          interface_traction_csv(system, *cy.ties, traction);
        const std::string csv_name = "static-interface-traction-" +
                                     Utilities::int_to_string(cycle, 2) +
                                     ".csv";
        if (Utilities::MPI::broadcast(comm, !csv.empty(), 0))
          {
            folder->write(csv_name, csv);
            jf.push_back(csv_name);
          }
        // this cycle's bodies as one multiblock of named blocks, every
        // cycle so far as one collection for ParaView
        if (parameters.output.write_vtu)
          {
            const auto               file_names = body_file_names(system);
            std::vector<std::string> block_names, files;
            for (unsigned int b = 0; b < system.bodies.size(); ++b)
              {
                block_names.push_back(system.bodies[b]->parameters.name);
                files.push_back(graphics_file_name(
                  "static", file_names[b], cycle, parameters.output, comm));
              }
            const auto vtm = [](const unsigned int k) {
              return "static_" + Utilities::int_to_string(k, 2) + ".vtm";
            };
            folder->write(vtm(cycle), assembly_vtm(files, block_names));
            std::vector<std::pair<double, std::vector<std::string>>> steps;
            for (unsigned int k = 0; k <= cycle; ++k)
              steps.emplace_back(k, std::vector<std::string>{vtm(k)});
            folder->write("static.pvd", assembly_pvd(steps));
            jf.push_back(vtm(cycle));
            jf.push_back("static.pvd");
          }
        c["graphics"] = jf;
      }
    end_phase(phases, "Output", timer);
    if (!parameters.test_mode)
      {
        pcout << "Cost: " << system.dof_map.n_dofs() << " DoFs, ";
        if (system.matrix_free)
          pcout << "matrix-free ("
                << num(Utilities::MPI::sum(
                         system.matrix_free->memory_consumption() / 1048576.,
                         comm),
                       3)
                << " MB of operator data and vectors)";
        else
          pcout << system.matrix.n_nonzero_elements() << " nonzeros";
        pcout << ", peak memory "
              << num(Utilities::MPI::max(peak_memory_mb(), comm), 4)
              << " MB/rank\n";
      }
    return rec;
  }
} // namespace meshtie
