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
    if (!parameters.test_mode)
      pcout << "Solving the static system ("
            << (cy.plan.static_method == SolverPlan::StaticMethod::direct ?
                  "direct" :
                cy.system->matrix_free ? "matrix-free CG" :
                                         "AMG-CG")
            << ") ..." << std::endl;
    solve_static_once(cy, solution, stats);
    // (with the automatic tolerance this includes the solves of the
    // estimate's enriched scene: its line in the log gives their time)
    end_phase(cy.phases, "Solve static", cy.timer);
    report_static_solve(cy, stats);
    cy.json["solver"] = static_solve_json(cy, stats);
  }

  void
  Simulator::solve_static_once(Cycle                         &cy,
                               TrilinosWrappers::MPI::Vector &solution,
                               SolveStatistics               &stats)
  {
    const ElasticSystem &system    = *cy.system;
    const bool           automatic = automatic_algebraic_error(cy);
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
            cy.plan.static_method == SolverPlan::StaticMethod::direct &&
            !system.any_mixed() &&
            parameters.error_estimate.method !=
              ErrorEstimateParameters::Method::none &&
            max_degree < 8;
          stats = solve_static(system,
                               parameters.solver,
                               cy.plan,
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
  }

  void
  Simulator::report_static_solve(Cycle &cy, const SolveStatistics &stats)
  {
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
  }

  Json
  Simulator::static_solve_json(const Cycle &cy, const SolveStatistics &stats)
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
    return js;
  }

  namespace
  {
    /** The stiffness scales of a static solution: E max|u| L (force) and
     * E max|u|^2 L (energy); stresses below 1e-8 of E max|u| / L are
     * round-off (a rigid motion): printed as 0, without a position. */
    StaticScales
    static_scales(const std::vector<std::unique_ptr<Body>> &bodies,
                  const ElasticSystem                      &system,
                  const StaticResults                      &res)
    {
      StaticScales scales;
      for (const auto &body : bodies)
        scales.e_max = std::max(scales.e_max, body->material.youngs_modulus);
      scales.length      = 2 * assembly_extent(system).second;
      scales.stiff_force = scales.e_max * res.max_displacement * scales.length;
      scales.no_strain =
        res.strain_energy < 1e-12 * scales.stiff_force * res.max_displacement;
      const double stress_scale =
        scales.e_max * res.max_displacement / std::max(scales.length, 1e-300);
      scales.stress_zero = 1e-8 * stress_scale;
      scales.force_scale = std::max(res.force_scale, scales.stiff_force);
      return scales;
    }

    /** Each support's reaction, printed (entries below @p scale's round-off
     * as 0) and for summary.json. */
    Json
    report_reactions(const ConditionalOStream                 &pcout,
                     const std::vector<std::unique_ptr<Body>> &bodies,
                     const StaticResults                      &res,
                     const double                              scale)
    {
      Json jreact = Json::array();
      for (const auto &rf : res.reactions)
        {
          pcout << "Reaction " << bodies[rf.body]->parameters.name << "/"
                << rf.condition << " = " << vec(rf.force, scale) << '\n';
          Json j;
          j["body"]      = bodies[rf.body]->parameters.name;
          j["condition"] = rf.condition;
          j["force"]     = json_vec(rf.force);
          jreact.push_back(j);
        }
      return jreact;
    }
  } // namespace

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
    const StaticScales scales = static_scales(bodies, system, res);
    if (scales.no_strain)
      pcout << "Strain energy = 0 (below 1e-12 E max|u|^2 L: round-off)\n";
    else
      pcout << "Strain energy = " << num(res.strain_energy) << '\n';
    const Json   jstress     = report_stresses(cy, res, scales);
    const double force_scale = scales.force_scale;
    pcout << "Applied force = " << vec(res.applied_force, force_scale) << '\n';
    const Json jpoint = report_point_forces(cy);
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
    const Json jreact = report_reactions(pcout, bodies, res, reaction_scale);
    jr["reactions"]   = jreact;
    jr["stress"]      = jstress;
    if (!res.reactions.empty())
      {
        const ForceBalance fb = measure_force_balance(cy, res, stats, scales);
        print_force_balance(cy, fb, stats);
        judge_force_balance(cy, fb, res, scales, jr);
      }
    jr["probes"] = report_probes(cy, res, scales);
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

  namespace
  {
    /** Cycle @p cycle's bodies as one multiblock of named blocks, every
     * cycle so far as one collection for ParaView; the files written. */
    std::vector<std::string>
    write_static_collection(OutputFolder           &folder,
                            const ElasticSystem    &system,
                            const OutputParameters &output,
                            const unsigned int      cycle)
    {
      const auto               file_names = body_file_names(system);
      std::vector<std::string> block_names, files;
      for (unsigned int b = 0; b < system.bodies.size(); ++b)
        {
          block_names.push_back(system.bodies[b]->parameters.name);
          files.push_back(graphics_file_name(
            "static", file_names[b], cycle, output, system.comm));
        }
      const auto vtm = [](const unsigned int k) {
        return "static_" + Utilities::int_to_string(k, 2) + ".vtm";
      };
      folder.write(vtm(cycle), assembly_vtm(files, block_names));
      std::vector<std::pair<double, std::vector<std::string>>> steps;
      for (unsigned int k = 0; k <= cycle; ++k)
        steps.emplace_back(k, std::vector<std::string>{vtm(k)});
      folder.write("static.pvd", assembly_pvd(steps));
      return {vtm(cycle), "static.pvd"};
    }

    /** The static run's cost: DoFs, the operator's size, peak memory
     * (collective). */
    std::string
    cost_line(const ElasticSystem &system)
    {
      std::ostringstream o;
      o << "Cost: " << system.dof_map.n_dofs() << " DoFs, ";
      if (system.matrix_free)
        o << "matrix-free ("
          << num(Utilities::MPI::sum(system.matrix_free->memory_consumption() /
                                       1048576.,
                                     system.comm),
                 3)
          << " MB of operator data and vectors)";
      else
        o << system.matrix.n_nonzero_elements() << " nonzeros";
      o << ", peak memory "
        << num(Utilities::MPI::max(peak_memory_mb(), system.comm), 4)
        << " MB/rank\n";
      return o.str();
    }
  } // namespace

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
          for (const auto &f : write_static_collection(
                 *folder, system, parameters.output, cycle))
            jf.push_back(f);
        c["graphics"] = jf;
      }
    end_phase(phases, "Output", timer);
    if (!parameters.test_mode)
      pcout << cost_line(system);
    return rec;
  }
} // namespace meshtie
