#include <meshtie/base/format.h>
#include <meshtie/output/field_output.h>
#include <meshtie/output/modal_postprocess.h>
#include <meshtie/output/output_folder.h>
#include <meshtie/output/stress_report.h>
#include <meshtie/solvers/modal_solver.h>
#include <meshtie/system/elastic_system.h>
#include <meshtie/ties/ties.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "cycle.h"

// The modal results reported (log, summary.json, graphics): the eigen-solver
// used, the rigid-body modes against the supports' count, the error estimate,
// the mode table with masses and files, the stresses of the shapes.
namespace meshtie
{
  double
  modal_frequency(const double lambda)
  {
    return (lambda < 0 ? -1. : 1.) * std::sqrt(std::abs(lambda)) /
           (2 * numbers::PI);
  }

  RigidModes
  count_rigid_modes(const ModalResults &res,
                    const unsigned int  expected_rigid_modes)
  {
    // The support check says how many rigid motions are free (E): the first
    // elastic frequency is f_(E+1). A rigid-body mode's eigenvalue is zero up
    // to the round-off of the shifted operator, about epsilon times the
    // largest eigenvalue of the pencil (estimated by max K_ii / M_ii over the
    // free DoFs): rigid if |lambda| <= 1e-12 lambda_max (~4500 epsilon), in
    // any unit system. Ties that break rigid motions (gaps tied without the
    // offset correction) leave modes far above that: spurious low modes.
    const unsigned int n = res.eigenvalues.size();
    RigidModes         rm;
    rm.lambda_max = res.lambda_max;
    rm.threshold  = 1e-12 * rm.lambda_max;
    rm.e          = std::min(expected_rigid_modes, n - 1);
    rm.f_elastic  = std::abs(modal_frequency(res.eigenvalues[rm.e]));
    for (unsigned int i = 0; i < n; ++i)
      if (rm.is_rigid(res.eigenvalues[i]))
        ++rm.n_zero;
      else if (i < rm.e)
        ++rm.n_near;
    return rm;
  }

  void
  Simulator::report_eigen_solver(const ModalResults &res)
  {
    const ModalParameters &mp = parameters.modes;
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
  }

  void
  Simulator::report_rigid_modes(const Cycle        &cy,
                                const ModalResults &res,
                                const RigidModes   &rm)
  {
    const unsigned int expected_rigid_modes = cy.expected_rigid_modes;
    const unsigned int n_zero = rm.n_zero, n_near = rm.n_near;
    const double       lambda_max = rm.lambda_max, f_elastic = rm.f_elastic;
    const Ties        &ties = *cy.ties;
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
  }

  void
  Simulator::report_modal_estimate(const ModalEstimate &est,
                                   const unsigned int   n)
  {
    const ModalParameters &mp = parameters.modes;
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
  }

  namespace
  {
    /** The mode table's estimate columns of mode @p i: the frequency's
     * estimated error and, with a consistent mass, the shape's. */
    std::string
    estimate_columns(const ModalEstimate &est,
                     const unsigned int   i,
                     const bool           lumped_mass)
    {
      std::ostringstream o;
      o << "   " << std::setw(10)
        << (std::isnan(est.frequency[i]) ?
              std::string("-") :
              num_or_below(est.frequency[i], est.floor / 2, 2));
      if (!lumped_mass)
        o << "   " << std::setw(10)
          << (std::isnan(est.shape[i]) ?
                std::string("-") :
                num_or_below(est.shape[i], std::sqrt(est.floor), 2));
      return o.str();
    }

    /** Mode @p i's entry in summary.json. */
    Json
    mode_json(const unsigned int   i,
              const ModalResults  &res,
              const ModalEstimate &est,
              const ModeMasses    &mm,
              const double         f,
              const bool           rigid)
    {
      Json j;
      j["mode"]         = i + 1;
      j["eigenvalue"]   = res.eigenvalues[i];
      j["frequency_hz"] = f;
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
      return j;
    }
  } // namespace

  ModeTable
  Simulator::mode_table(const Cycle        &cy,
                        const ModalResults &res,
                        const RigidModes   &rm,
                        const double        m_total)
  {
    const ElasticSystem   &system = *cy.system;
    const Ties            &ties   = *cy.ties;
    const ModalParameters &mp     = parameters.modes;
    const ModalEstimate   &est    = cy.modal_estimate;
    const unsigned int     n      = res.eigenvalues.size();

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
    ModeTable                                               table;
    std::vector<LinearAlgebra::distributed::Vector<double>> phi(
      system.bodies.size());
    for (unsigned int i = 0; i < n; ++i)
      {
        for (unsigned int b = 0; b < system.bodies.size(); ++b)
          system.extract_body_vector(res.modes[i], b, phi[b]);
        const ModeMasses mm    = mode_masses(system, phi, mp.lumped_mass);
        const double     f     = modal_frequency(res.eigenvalues[i]);
        const bool       rigid = rm.is_rigid(res.eigenvalues[i]);
        table.labels.push_back("mode " + std::to_string(i + 1) + ": " +
                               (rigid ? "rigid, " : "") + num(f, 12) + " Hz");
        table.effective_sum += mm.effective_mass;
        table.max_residual = std::max(table.max_residual, res.residuals[i]);
        std::ostringstream o;
        o << "  " << std::setw(4) << i + 1 << "   " << std::setw(14)
          << (rigid ? (full_table ? "rigid, |f|/f" + std::to_string(rm.e + 1) +
                                      " " + num(std::abs(f) / rm.f_elastic, 1) :
                                    std::string("~0 (rigid)")) :
                      num(f));
        if (est.available)
          o << estimate_columns(est, i, mp.lumped_mass);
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
        table.modes.push_back(mode_json(i, res, est, mm, f, rigid));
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
    return table;
  }

  void
  Simulator::write_mode_collection(const ElasticSystem            &system,
                                   const std::vector<std::string> &labels)
  {
    if (!parameters.test_mode && parameters.output.write_vtu)
      {
        const auto               file_names = body_file_names(system);
        std::vector<std::string> block_names;
        for (const auto &body : system.bodies)
          block_names.push_back(body->parameters.name);
        std::vector<std::pair<double, std::vector<std::string>>> steps;
        for (unsigned int i = 0; i < labels.size(); ++i)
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
        folder->write("modes.pvd", assembly_pvd(steps, labels));
      }
  }

  void
  Simulator::report_mode_stresses(const Cycle        &cy,
                                  const ModalResults &res,
                                  const RigidModes   &rm,
                                  Json               &modes)
  {
    const ElasticSystem   &system = *cy.system;
    const ModalParameters &mp     = parameters.modes;
    const unsigned int     n      = res.eigenvalues.size();
    std::vector<LinearAlgebra::distributed::Vector<double>> phi(
      system.bodies.size());
    {
      pcout
        << "Mode stresses (mass-normalized shapes, per unit modal coordinate):\n";
      for (unsigned int i = 0; i < n; ++i)
        {
          if (rm.is_rigid(res.eigenvalues[i]))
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
          modes[i]["stress"]               = js;
          modes[i]["stress_normalization"] = "mass (phi^T M phi = 1)";
        }
    }
  }
} // namespace meshtie
