#include <deal.II/base/mpi.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/exit_status.h>
#include <meshtie/base/format.h>
#include <meshtie/output/field_output.h>
#include <meshtie/output/modal_postprocess.h>
#include <meshtie/output/output_folder.h>
#include <meshtie/output/stress_report.h>
#include <meshtie/simulator/simulator.h>
#include <meshtie/solvers/modal_solver.h>
#include <meshtie/system/elastic_system.h>
#include <meshtie/system/matrix_free_operator.h>
#include <meshtie/system/rigid_modes.h>
#include <meshtie/ties/ties.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "cycle.h"

// The modal phase of a run: mass matrix, eigen-solve, rigid-body mode count,
// per-mode results, mode shapes and reference-frequency checks.
namespace meshtie
{
  namespace
  {
    /** The effective masses of the computed modes, fractions of the total. */
    std::string
    effective_mass_line(const Tensor<1, 3> &effective_sum, const double m_total)
    {
      std::string line =
        "Effective mass of the computed modes (fraction of total):";
      for (unsigned int d = 0; d < 3; ++d)
        line += " " + num(std::abs(effective_sum[d] / m_total) < 1e-8 ?
                            0. :
                            effective_sum[d] / m_total,
                          4);
      return line + "\n";
    }

    /** The eigen-solver's entry in summary.json. */
    Json
    eigen_solver_json(const ModalResults &res,
                      const RigidModes   &rm,
                      const unsigned int  expected_rigid_modes,
                      const double        m_total,
                      const bool          lumped_mass)
    {
      Json js;
      js["shift"]                     = res.shift;
      js["inner_solver"]              = res.inner_solver;
      js["method"]                    = res.method;
      js["restarts"]                  = res.restarts;
      js["operator_applications"]     = res.operator_applications;
      js["inner_cg_iterations"]       = res.inner_iterations;
      js["deflated_rigid_modes"]      = res.n_deflated;
      js["multigrid_coarse_dofs"]     = res.coarse_dofs;
      js["factorization_time_s"]      = res.factorization_time;
      js["eigen_time_s"]              = res.eigen_time;
      js["mass_matrix"]               = lumped_mass ? "spectral" : "consistent";
      js["rigid_body_modes"]          = rm.n_zero;
      js["expected_rigid_body_modes"] = expected_rigid_modes;
      js["total_mass"]                = m_total;
      return js;
    }
  } // namespace

  ModalResults
  Simulator::solve_modal_system(
    Cycle                                            &cy,
    const bool                                        talk,
    const std::vector<TrilinosWrappers::MPI::Vector> *start)
  {
    ElasticSystem         &system = *cy.system;
    Json                  &phases = cy.phases;
    Timer                 &timer  = cy.timer;
    const ModalParameters &mp     = parameters.modes;
    const bool             matrix_free =
      cy.plan.modal_operator == SolverPlan::Operator::matrix_free;
    // what the static phase left may not be what the modes need
    // (the user's scene's phases in the timing table; the estimate's scene
    // counts as its own)
    auto scope = [&](const std::string &name) {
      return talk ? std::make_unique<TimerOutput::Scope>(timer_output, name) :
                    nullptr;
    };
    if (matrix_free && !system.matrix_free)
      {
        const auto s = scope("Matrix-free operator");
        system.matrix.clear();
        system.matrix_free =
          std::make_unique<MatrixFreeElasticOperator>(system);
        end_phase(phases, "Matrix-free operator", timer);
      }
    else if (!matrix_free && system.matrix.m() == 0)
      {
        const auto s = scope("Assemble stiffness");
        system.setup_matrix();
        system.assemble();
        end_phase(phases, "Assemble stiffness", timer);
      }
    TrilinosWrappers::SparseMatrix mass;
    if (!matrix_free)
      {
        const auto s = scope("Assemble mass");
        system.assemble_mass(mp.lumped_mass, mass);
        end_phase(phases, "Assemble mass", timer);
      }
    MESHTIE_REQUIRE(
      !(cy.expected_rigid_modes > 0 && mp.shift == 0),
      "subsection 'Modal analysis': 'Shift' is 0, but the supports leave " +
        std::to_string(cy.expected_rigid_modes) +
        " rigid-body motions free, so K - 0 M is singular and cannot be "
        "factorized. Use a negative shift (or 'automatic', which is below zero).");
    if (talk && !parameters.test_mode)
      pcout << "Solving for " << mp.n_modes << " modes ..." << std::endl;
    const auto   s = scope("Eigen solve");
    ModalResults res =
      start ? improve_modes(system,
                            matrix_free ? nullptr : &mass,
                            mp,
                            parameters.solver,
                            cy.plan,
                            free_rigid_motions(system, cy.free_groups),
                            *start,
                            talk ? "" : "the error estimate at p + 1") :
              solve_modes(system,
                          matrix_free ? nullptr : &mass,
                          mp,
                          parameters.solver,
                          cy.plan,
                          free_rigid_motions(system, cy.free_groups),
                          talk ? "" : "the error estimate at p + 1");
    end_phase(phases, "Eigen solve", timer);
    return res;
  }

  void
  Simulator::run_modal(Cycle &cy)
  {
    ElasticSystem         &system               = *cy.system;
    const unsigned int     expected_rigid_modes = cy.expected_rigid_modes;
    Json                  &c                    = cy.json;
    Json                  &phases               = cy.phases;
    Timer                 &timer                = cy.timer;
    const ModalParameters &mp                   = parameters.modes;
    const ModalResults     res                  = solve_modal_system(cy, true);

    const unsigned int n  = res.eigenvalues.size();
    const RigidModes   rm = count_rigid_modes(res, expected_rigid_modes);
    report_eigen_solver(res);
    const double m_total = total_mass(system);
    pcout << "Total mass = " << num(m_total) << '\n';
    report_rigid_modes(cy, res, rm);
    // the estimate of the discretisation error: a column of the table (not
    // of modes the eigen-solver did not converge, which fail the run below)
    const bool converged = std::all_of(res.residuals.begin(),
                                       res.residuals.end(),
                                       [](const double r) { return r < 1e-4; });
    if (converged)
      {
        TimerOutput::Scope scope(timer_output, "Error estimate (modes)");
        cy.modal_estimate = estimate_modal_error(cy, res);
      }
    if (cy.modal_estimate.available)
      end_phase(phases, "Error estimate (modes)", timer);
    const ModalEstimate &est = cy.modal_estimate;
    if (est.available)
      report_modal_estimate(est, n);
    // (the mode table, masses and files: the phase "Output (modes)")
    auto output_scope =
      parameters.test_mode ?
        nullptr :
        std::make_unique<TimerOutput::Scope>(timer_output, "Output (modes)");
    ModeTable    table         = mode_table(cy, res, rm, m_total);
    Json        &jmodes        = table.modes;
    Tensor<1, 3> effective_sum = table.effective_sum;
    const double max_residual  = table.max_residual;
    // every mode as one multiblock of named blocks (the bodies), all modes
    // as one collection, one mode per "time" (the mode number), the
    // frequency in the comment before each step (and as each file's TIME
    // field data)
    write_mode_collection(system, table.labels);
    // the stresses of the mass-normalized shapes (collective)
    if (mp.mode_stresses)
      report_mode_stresses(cy, res, rm, jmodes);
    output_scope.reset();
    end_phase(phases, "Output", timer);
    pcout << effective_mass_line(effective_sum, m_total);
    pcout << "Eigen-residuals ||K x - lambda M x|| / ||K x||: "
          << (max_residual < 1e-6 ? std::string("all below 1e-6") :
                                    "largest " + num(max_residual, 3))
          << '\n';
    if (!parameters.test_mode)
      pcout << "Cost: " << system.dof_map.n_dofs() << " DoFs, " << n
            << " modes, "
            << (system.matrix_free ?
                  std::string("matrix-free operator") :
                  std::to_string(system.matrix.n_nonzero_elements()) +
                    " nonzeros of K")
            << ", peak memory "
            << num(Utilities::MPI::max(peak_memory_mb(), comm), 4)
            << " MB/rank\n";
    if (!(max_residual < 1e-4))
      throw ComputationError(
        "the eigen-solver returned modes with residual up to " +
        num(max_residual, 3) +
        "; tighten 'Tolerance' in subsection "
        "'Modal analysis'.");

    cy.frequencies.clear();
    cy.rigid.clear();
    for (unsigned int i = 0; i < n; ++i)
      {
        cy.frequencies.push_back(modal_frequency(res.eigenvalues[i]));
        cy.rigid.push_back(rm.is_rigid(res.eigenvalues[i]));
      }
    // (a target step's modes are checked when the target mode ends)
    if (!cy.defer_modal_checks)
      check_reference_frequencies(cy);

    c["eigen_solver"] =
      eigen_solver_json(res, rm, expected_rigid_modes, m_total, mp.lumped_mass);
    c["modes"] = jmodes;
  }

  void
  Simulator::check_reference_frequencies(Cycle &cy)
  {
    const unsigned int   n   = cy.frequencies.size();
    const ModalEstimate &est = cy.modal_estimate;
    // reference frequencies
    const auto &refs = parameters.verification.reference_frequencies;
    if (!refs.empty())
      {
        std::ostringstream failures;
        double             worst = 0;
        for (unsigned int i = 0; i < refs.size(); ++i)
          {
            if (i >= n)
              {
                failures << "\n  mode " << i + 1
                         << " was not computed ('Number of modes' " << n << ")";
                continue;
              }
            const double f = cy.frequencies[i];
            if (refs[i] == 0)
              {
                if (!cy.rigid[i])
                  failures << "\n  mode " << i + 1
                           << " should be a rigid-body mode but has "
                           << num(f, 4) << " Hz";
                continue;
              }
            const double dev = std::abs(f - refs[i]) / refs[i];
            worst            = std::max(worst, dev);
            if (!(dev <= parameters.verification.frequency_tolerance))
              failures << "\n  mode " << i + 1 << ": " << num(f, 6)
                       << " Hz deviates from the "
                       << "reference " << num(refs[i], 6) << " Hz by "
                       << num(dev, 3) << " (relative), more than "
                       << parameters.verification.frequency_tolerance;
          }
        if (!failures.str().empty())
          throw VerificationError(
            "verification failed (subsection Verification):" + failures.str());
        // (below 1e-9: the references' own digits and the solver's tolerance)
        pcout << "Reference frequencies: largest relative deviation "
              << num_or_below(worst, 1e-9, 3) << " (limit "
              << parameters.verification.frequency_tolerance << "): passed\n";

        // honesty of the estimate where the references are accurate answers
        // (their 'Reference accuracy') and the deviation is well above it
        const double accuracy = parameters.verification.reference_accuracy;
        if (est.available && accuracy > 0)
          {
            const auto &range = parameters.verification.effectivity_range;
            std::string line, outside;
            Json        jeff = Json::object();
            for (unsigned int i = 0; i < refs.size() && i < n; ++i)
              {
                if (refs[i] == 0 || std::isnan(est.frequency[i]))
                  continue;
                const double error =
                  std::abs(cy.frequencies[i] - refs[i]) / refs[i];
                if (!(error > 10 * accuracy &&
                      est.frequency[i] > est.floor / 2))
                  continue;
                const double       index = est.frequency[i] / error;
                std::ostringstream o;
                o << std::fixed << std::setprecision(2) << index;
                line += (line.empty() ? "" : ", ") + std::to_string(i + 1) +
                        ": " + o.str();
                jeff["mode " + std::to_string(i + 1)] = index;
                if (!range.empty() && !(index >= range[0] && index <= range[1]))
                  outside +=
                    "\n  mode " + std::to_string(i + 1) + ": " + num(index, 3);
              }
            if (!line.empty())
              {
                pcout
                  << "Effectivity of the frequency estimates (estimate / deviation from the "
                     "reference), mode: "
                  << line
                  << (range.empty() ? std::string() :
                                      " (checked: within [" + num(range[0]) +
                                        ", " + num(range[1]) + "])")
                  << '\n';
                cy.json["modal_error_estimate"]["effectivity"] = jeff;
              }
            if (!outside.empty())
              throw VerificationError(
                "verification failed (subsection Verification): the "
                "effectivity of the frequency error estimate is outside "
                "'Effectivity range' = [" +
                num(range[0]) + ", " + num(range[1]) + "]:" + outside);
          }
      }
  }

} // namespace meshtie
