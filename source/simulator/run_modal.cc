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
    std::string            why;
    const bool             matrix_free = modal_matrix_free(system, mp, why);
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
        "factorized. Use a negative shift (or 'auto', which is below zero).");
    if (talk && !parameters.test_mode)
      pcout << "Solving for " << mp.n_modes << " modes ..." << std::endl;
    const auto   s = scope("Eigen solve");
    ModalResults res =
      start ? improve_modes(system,
                            matrix_free ? nullptr : &mass,
                            mp,
                            parameters.solver,
                            free_rigid_motions(system, cy.free_groups),
                            *start,
                            talk ? "" : "the error estimate at p + 1") :
              solve_modes(system,
                          matrix_free ? nullptr : &mass,
                          mp,
                          parameters.solver,
                          free_rigid_motions(system, cy.free_groups),
                          talk ? "" : "the error estimate at p + 1");
    end_phase(phases, "Eigen solve", timer);
    return res;
  }

  void
  Simulator::run_modal(Cycle &cy)
  {
    ElasticSystem         &system               = *cy.system;
    const Ties            &ties                 = *cy.ties;
    const unsigned int     expected_rigid_modes = cy.expected_rigid_modes;
    Json                  &c                    = cy.json;
    Json                  &phases               = cy.phases;
    Timer                 &timer                = cy.timer;
    const ModalParameters &mp                   = parameters.modes;
    const ModalResults     res                  = solve_modal_system(cy, true);

    const unsigned int n         = res.eigenvalues.size();
    auto               frequency = [](const double lambda) {
      return (lambda < 0 ? -1. : 1.) * std::sqrt(std::abs(lambda)) /
             (2 * numbers::PI);
    };
    // The support check says how many rigid motions are free (E): the first
    // elastic frequency is f_(E+1). A rigid-body mode's eigenvalue is zero up
    // to the round-off of the shifted operator, about epsilon times the
    // largest eigenvalue of the pencil (estimated by max K_ii / M_ii over the
    // free DoFs): rigid if |lambda| <= 1e-12 lambda_max (~4500 epsilon), in
    // any unit system. Ties that break rigid motions (gaps tied without the
    // offset correction) leave modes far above that: spurious low modes.
    const double       lambda_max      = res.lambda_max;
    const double       rigid_threshold = 1e-12 * lambda_max;
    const unsigned int e               = std::min(expected_rigid_modes, n - 1);
    const double       f_elastic = std::abs(frequency(res.eigenvalues[e]));
    const auto         is_rigid  = [&](const double lambda) {
      return std::abs(lambda) <= rigid_threshold;
    };
    unsigned int n_zero = 0, n_near = 0;
    for (unsigned int i = 0; i < n; ++i)
      if (is_rigid(res.eigenvalues[i]))
        ++n_zero;
      else if (i < e)
        ++n_near;
    if (res.dense)
      pcout << "Eigen-solver: dense (LAPACK, every mode of the " << res.n_free
            << " free DoFs: a small model), "
            << (mp.lumped_mass ? "spectral (lumped)" : "consistent") << " mass";
    else
      pcout << "Eigen-solver: " << res.method << ", shift " << num(res.shift, 4)
            << " (rad/s)^2"
            << (res.method == "LOBPCG" ?
                  " (of the preconditioner's K - sigma M)" :
                  "")
            << ", " << (mp.lumped_mass ? "spectral (lumped)" : "consistent")
            << " mass, inner solver " << res.inner_solver;
    if (!parameters.test_mode && !res.dense)
      {
        // counts change with the processor and the BLAS kernel
        pcout << "; " << res.restarts << " iterations, "
              << res.operator_applications
              << (res.method == "LOBPCG" ? " block products with K" :
                                           " operator applications");
        if (res.inner_iterations > 0)
          pcout << ", " << res.inner_iterations << " inner CG iterations";
        if (res.coarse_dofs > 0)
          pcout << ", " << res.coarse_dofs << " coarse DoFs";
      }
    pcout << '\n';
    if (!res.unused_entries.empty())
      {
        std::string list;
        for (const auto &e : res.unused_entries)
          list += (list.empty() ? "" : ", ") + e;
        pcout
          << "Warning: subsection 'Modal analysis' gives " << list
          << ", which the dense solve of this "
          << "small model (" << res.n_free
          << " free DoFs: every eigenpair from LAPACK) does not use; "
          << "they are for Krylov-Schur and LOBPCG, which models above 400 free DoFs get (or smaller "
          << "ones with 'Inner solver' = direct or AMG-CG, if their Krylov basis fits).\n";
      }
    const double m_total = total_mass(system);
    pcout << "Total mass = " << num(m_total) << '\n';
    pcout
      << "Rigid-body modes: " << n_zero
      << " (|lambda| within the round-off of the shifted operator, 1e-12 of the largest "
         "eigenvalue";
    if (!parameters.test_mode)
      pcout << " " << num(lambda_max, 3) << " (rad/s)^2";
    pcout << ")";
    if (res.n_deflated > 0)
      pcout
        << ", " << res.n_deflated
        << " of them deflated exactly (rigid motions the supports leave free and the ties "
           "reproduce)";
    if (n_zero != expected_rigid_modes || n_near > 0)
      pcout
        << "\nWarning: the supports leave " << expected_rigid_modes
        << " rigid-body motions free, but " << n_zero
        << " zero-frequency modes and " << n_near
        << " spurious low modes (above the round-off of the operator, below the "
        << "first elastic frequency " << num(f_elastic, 4)
        << " Hz) were found: "
        << (ties.lines.empty() ?
              std::string("check the supports.") :
              std::string(
                "check the ties (gaps without the offset correction give "
                "spurious rigid frequencies) and the supports."));
    pcout << '\n';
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
      {
        double worst_f = 0, worst_s = 0;
        for (unsigned int i = 0; i < n; ++i)
          if (!std::isnan(est.frequency[i]))
            {
              worst_f = std::max(worst_f, est.frequency[i]);
              worst_s =
                std::max(worst_s, std::isnan(est.shape[i]) ? 0. : est.shape[i]);
            }
        pcout
          << "Error estimate of the modes (p-hierarchical, every order + 1 on the same meshes"
          << (parameters.test_mode ?
                std::string() :
                ", " + std::to_string(est.enriched_dofs) + " DoFs, " +
                  (est.subspace_steps > 0 ?
                     std::to_string(est.subspace_steps) +
                       " subspace-iteration steps from the modes at p, " :
                     std::string()) +
                  num(est.time, 3) + " s")
          << "): frequencies relative "
          << num_or_below(worst_f, est.floor / 2, 3) << " at most";
        if (!mp.lumped_mass)
          pcout << ", mode shapes (energy) "
                << num_or_below(worst_s, std::sqrt(est.floor), 3);
        else
          pcout << " (no mode-shape estimate with the lumped mass)";
        pcout << '\n';
        // (an engineer reads the frequencies as answers: say when they are not)
        if (worst_f > 0.1)
          {
            std::string modes;
            for (unsigned int i = 0; i < n; ++i)
              if (est.frequency[i] > 0.1)
                modes += (modes.empty() ? "" : ", ") + std::to_string(i + 1);
            pcout
              << "Warning: the estimated error of the frequencies of mode"
              << (modes.find(',') != std::string::npos ? "s " : " ") << modes
              << " is above 10 % (up to " << num(100 * worst_f, 3)
              << " %): the meshes and orders are too coarse for them. Raise 'Polynomial "
                 "degree' or refine the meshes.\n";
          }
      }
    auto est_column = [&](const unsigned int i) {
      std::ostringstream o;
      o << "   " << std::setw(10)
        << (std::isnan(est.frequency[i]) ?
              std::string("-") :
              num_or_below(est.frequency[i], est.floor / 2, 2));
      if (!mp.lumped_mass)
        o << "   " << std::setw(10)
          << (std::isnan(est.shape[i]) ?
                std::string("-") :
                num_or_below(est.shape[i], std::sqrt(est.floor), 2));
      return o.str();
    };
    // test mode: only basis-independent figures (degenerate modes may rotate)
    const bool        full_table = !parameters.test_mode;
    const std::string est_head =
      est.available ?
        std::string("   est. error") + (mp.lumped_mass ? "" : "   shape err.") :
        std::string();
    if (full_table)
      pcout
        << "  mode   frequency [Hz]" << est_head
        << "   residual   gen. mass     eff. mass x/y/z (fraction of total)\n";
    else
      pcout << "  mode   frequency [Hz]" << est_head << "\n";
    Tensor<1, 3> effective_sum;
    double       max_residual = 0;
    // (the mode table, masses and files: the phase "Output (modes)")
    auto output_scope =
      parameters.test_mode ?
        nullptr :
        std::make_unique<TimerOutput::Scope>(timer_output, "Output (modes)");
    Json                     jmodes = Json::array();
    std::vector<std::string> mode_labels;
    std::vector<LinearAlgebra::distributed::Vector<double>> phi(
      system.bodies.size());
    for (unsigned int i = 0; i < n; ++i)
      {
        for (unsigned int b = 0; b < system.bodies.size(); ++b)
          system.extract_body_vector(res.modes[i], b, phi[b]);
        const ModeMasses mm    = mode_masses(system, phi, mp.lumped_mass);
        const double     f     = frequency(res.eigenvalues[i]);
        const bool       rigid = is_rigid(res.eigenvalues[i]);
        mode_labels.push_back("mode " + std::to_string(i + 1) + ": " +
                              (rigid ? "rigid, " : "") + num(f, 12) + " Hz");
        effective_sum += mm.effective_mass;
        max_residual = std::max(max_residual, res.residuals[i]);
        std::ostringstream o;
        o << "  " << std::setw(4) << i + 1 << "   " << std::setw(14)
          << (rigid ? (full_table ? "rigid, |f|/f" + std::to_string(e + 1) +
                                      " " + num(std::abs(f) / f_elastic, 1) :
                                    std::string("~0 (rigid)")) :
                      num(f));
        if (est.available)
          o << est_column(i);
        if (full_table)
          {
            o << "   " << std::setw(8)
              << (res.residuals[i] < 1e-10 ? std::string("< 1e-10") :
                                             num(res.residuals[i], 2))
              << "   " << std::setw(10) << num(mm.generalized_mass, 4) << "   ";
            for (unsigned int d = 0; d < 3; ++d)
              o << (d ? " " : "")
                << num(std::abs(mm.effective_mass[d] / m_total) < 1e-8 ?
                         0. :
                         mm.effective_mass[d] / m_total,
                       3);
          }
        pcout << o.str() << '\n';
        Json j;
        j["mode"]         = i + 1;
        j["eigenvalue"]   = res.eigenvalues[i];
        j["frequency_hz"] = frequency(res.eigenvalues[i]);
        j["rigid_body"]   = rigid;
        if (est.available && !std::isnan(est.frequency[i]))
          {
            j["estimated_relative_error"] = est.frequency[i];
            if (!std::isnan(est.shape[i]))
              j["estimated_shape_error"] = est.shape[i];
            j["enriched_frequency_hz"] = est.enriched[i];
          }
        j["residual"]         = res.residuals[i];
        j["generalized_mass"] = mm.generalized_mass;
        j["participation"]    = Json::array();
        j["effective_mass"]   = Json::array();
        for (unsigned int d = 0; d < 3; ++d)
          {
            j["participation"].push_back(mm.participation[d]);
            j["effective_mass"].push_back(mm.effective_mass[d]);
          }
        jmodes.push_back(j);
        if (!parameters.test_mode &&
            (parameters.output.write_vtu || parameters.output.write_hdf5))
          // the frequency as the files' TIME, the mode number as CYCLE
          {
            // listed before they are written (a killed run's files are
            // known), again after (a .pvtu's pieces)
            for (const auto &file :
                 static_field_files(system, parameters.output, i + 1, "mode"))
              folder->record(file);
            for (const auto &file : write_static_fields(system,
                                                        phi,
                                                        ties,
                                                        InterfaceTraction(),
                                                        parameters.output,
                                                        i + 1,
                                                        "mode",
                                                        f))
              folder->record(file);
          }
      }
    // every mode as one multiblock of named blocks (the bodies), all modes
    // as one collection, one mode per "time" (the mode number), the
    // frequency in the comment before each step (and as each file's TIME
    // field data)
    if (!parameters.test_mode && parameters.output.write_vtu)
      {
        const auto               file_names = body_file_names(system);
        std::vector<std::string> block_names;
        for (const auto &body : system.bodies)
          block_names.push_back(body->parameters.name);
        std::vector<std::pair<double, std::vector<std::string>>> steps;
        for (unsigned int i = 0; i < n; ++i)
          {
            std::vector<std::string> files;
            for (const auto &file_name : file_names)
              files.push_back(graphics_file_name(
                "mode", file_name, i + 1, parameters.output, comm));
            const std::string vtm =
              "modes_" + Utilities::int_to_string(i + 1, 2) + ".vtm";
            folder->write(vtm, assembly_vtm(files, block_names));
            steps.emplace_back(i + 1, std::vector<std::string>{vtm});
          }
        folder->write("modes.pvd", assembly_pvd(steps, mode_labels));
      }
    // the stresses of the mass-normalized shapes (collective)
    if (mp.mode_stresses)
      {
        pcout
          << "Mode stresses (mass-normalized shapes, per unit modal coordinate):\n";
        for (unsigned int i = 0; i < n; ++i)
          {
            if (is_rigid(res.eigenvalues[i]))
              continue;
            for (unsigned int b = 0; b < system.bodies.size(); ++b)
              system.extract_body_vector(res.modes[i], b, phi[b]);
            const ModeMasses mm = mode_masses(system, phi, mp.lumped_mass);
            const double     scale =
              1. / std::sqrt(std::max(mm.generalized_mass, 1e-300));
            for (auto &v : phi)
              v *= scale;
            const std::vector<BodyStress> bs =
              stress_extremes(system, phi, nullptr);
            unsigned int top = 0;
            for (unsigned int b = 1; b < bs.size(); ++b)
              if (bs[b].von_mises.value > bs[top].von_mises.value)
                top = b;
            pcout << "  mode " << i + 1 << ": von Mises max "
                  << num(bs[top].von_mises.value, 5) << " in body "
                  << system.bodies[top]->parameters.name << " at "
                  << vec(Tensor<1, 3>(bs[top].von_mises.point), 0, 5);
            if (bs.size() > 1)
              {
                pcout << "; per body";
                for (unsigned int b = 0; b < bs.size(); ++b)
                  pcout << (b ? ", " : " ") << system.bodies[b]->parameters.name
                        << ' ' << num(bs[b].von_mises.value, 4);
              }
            pcout << '\n';
            Json js = Json::array();
            for (unsigned int b = 0; b < bs.size(); ++b)
              {
                Json jb;
                jb["body"]          = system.bodies[b]->parameters.name;
                jb["von_mises_max"] = bs[b].von_mises.value;
                jb["von_mises_max_at"] =
                  json_vec(Tensor<1, 3>(bs[b].von_mises.point));
                jb["max_principal"] = bs[b].max_principal.value;
                jb["max_principal_at"] =
                  json_vec(Tensor<1, 3>(bs[b].max_principal.point));
                jb["min_principal"] = bs[b].min_principal.value;
                jb["min_principal_at"] =
                  json_vec(Tensor<1, 3>(bs[b].min_principal.point));
                js.push_back(jb);
              }
            jmodes[i]["stress"]               = js;
            jmodes[i]["stress_normalization"] = "mass (phi^T M phi = 1)";
          }
      }
    output_scope.reset();
    end_phase(phases, "Output", timer);
    pcout << "Effective mass of the computed modes (fraction of total): "
          << num(std::abs(effective_sum[0] / m_total) < 1e-8 ?
                   0. :
                   effective_sum[0] / m_total,
                 4)
          << " "
          << num(std::abs(effective_sum[1] / m_total) < 1e-8 ?
                   0. :
                   effective_sum[1] / m_total,
                 4)
          << " "
          << num(std::abs(effective_sum[2] / m_total) < 1e-8 ?
                   0. :
                   effective_sum[2] / m_total,
                 4)
          << '\n';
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
        cy.frequencies.push_back(frequency(res.eigenvalues[i]));
        cy.rigid.push_back(is_rigid(res.eigenvalues[i]));
      }
    // (a target step's modes are checked when the target mode ends)
    if (!cy.defer_modal_checks)
      check_reference_frequencies(cy);

    Json js;
    js["shift"]                 = res.shift;
    js["inner_solver"]          = res.inner_solver;
    js["method"]                = res.method;
    js["restarts"]              = res.restarts;
    js["operator_applications"] = res.operator_applications;
    js["inner_cg_iterations"]   = res.inner_iterations;
    js["deflated_rigid_modes"]  = res.n_deflated;
    js["multigrid_coarse_dofs"] = res.coarse_dofs;
    js["factorization_time_s"]  = res.factorization_time;
    js["eigen_time_s"]          = res.eigen_time;
    js["mass_matrix"]           = mp.lumped_mass ? "spectral" : "consistent";
    js["rigid_body_modes"]      = n_zero;
    js["expected_rigid_body_modes"] = expected_rigid_modes;
    js["total_mass"]                = m_total;
    c["eigen_solver"]               = js;
    c["modes"]                      = jmodes;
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
