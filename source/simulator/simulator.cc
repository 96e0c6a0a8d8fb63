#include <deal.II/base/exceptions.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/revision.h>
#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/exit_status.h>
#include <meshtie/base/format.h>
#include <meshtie/base/log.h>
#include <meshtie/output/output_folder.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>

#include "cycle.h"

// The driver: input copies, the loop over refinement cycles (each a sequence
// of phases: run_scene.cc builds the scene, run_static.cc and run_modal.cc
// solve it and report), the convergence table and the verdict.
namespace meshtie
{
  Simulator::Simulator(const Parameters &parameters_,
                       ParameterHandler &prm_,
                       const MPI_Comm    comm_)
    : parameters(parameters_)
    , prm(prm_)
    , comm(comm_)
    , pcout(std::cout, Utilities::MPI::this_mpi_process(comm_) == 0)
    // MPI_COMM_SELF: no collective calls when a phase ends by an exception
    , timer_output(MPI_COMM_SELF,
                   pcout,
                   TimerOutput::never,
                   TimerOutput::wall_times)
  {}

  Simulator::~Simulator() = default;

  void
  Simulator::write_input_copies()
  {
    folder = std::make_unique<OutputFolder>(parameters.output.directory,
                                            parameters.input_file,
                                            comm);
    folder->overrides  = parameters.overrides;
    folder->input_text = parameters.input_text;
    folder->record("log.txt");
    if (Utilities::MPI::this_mpi_process(comm) == 0 &&
        !log_to_file(parameters.output.directory + "/log.txt"))
      pcout << "Warning: cannot write " << parameters.output.directory
            << "/log.txt; the log is on the standard output only.\n";
    // (not in test mode: it depends on what the folder held, not on the scene)
    if (!folder->cleanup_note().empty() && !parameters.test_mode)
      pcout << folder->cleanup_note() << '\n';
    std::ostringstream all;
    prm.print_parameters(all, ParameterHandler::PRM);
    folder->write("original.prm", parameters.input_text);
    if (!parameters.deck_file.empty())
      {
        folder->write("deck.prm", parameters.deck_parameters);
        folder->write("deck.msh", parameters.deck_mesh);
      }
    folder->write("parameters.prm", all.str());
  }

  void
  Simulator::end_phase(Json &phases, const std::string &name, Timer &timer)
  {
    const double t    = timer.wall_time();
    const double peak = Utilities::MPI::max(peak_memory_mb(), comm);
    const double sum  = Utilities::MPI::sum(peak_memory_mb(), comm);
    Json         p;
    p["phase"]                    = name;
    p["wall_time_s"]              = t;
    p["peak_memory_mb_max_rank"]  = peak;
    p["peak_memory_mb_all_ranks"] = sum;
    phases.push_back(p);
    timer.restart();
  }

  void
  Simulator::run()
  {
    const unsigned int n_ranks = Utilities::MPI::n_mpi_processes(comm);
    if (!parameters.test_mode)
      {
        pcout << "# meshtie " << MESHTIE_VERSION << " | deal.II "
              << DEAL_II_PACKAGE_VERSION
#ifdef DEBUG
              << " | Debug"
#else
              << " | Release"
#endif
              << " | " << n_ranks << " MPI rank" << (n_ranks > 1 ? "s" : "")
              << '\n'
              << "# input: " << parameters.input_file << '\n';
      }
    if (!parameters.overrides.empty())
      {
        pcout << "Command-line overrides (after the file):";
        for (const auto &o : parameters.overrides)
          pcout << (&o == &parameters.overrides.front() ? " " : "; ") << o;
        pcout << '\n';
      }
    if (!parameters.deck_file.empty())
      {
        pcout << "Deck "
              << (parameters.test_mode ?
                    std::filesystem::path(parameters.deck_file)
                      .filename()
                      .string() :
                    parameters.deck_file)
              << " translated (" << parameters.output.directory
              << "/deck.prm, deck.msh)\n";
        for (const auto &n : parameters.deck_notes)
          pcout << n << '\n';
      }
    write_input_copies();
    summary["meshtie_version"] = MESHTIE_VERSION;
    summary["deal.II_version"] = DEAL_II_PACKAGE_VERSION;
    summary["mpi_ranks"]       = n_ranks;
    summary["input"]           = parameters.input_file;
    Json cycles                = Json::array();


    std::vector<CycleRecord> records;
    // (a dry run builds the first scene: the target mode's first step too)
    if (parameters.target.enabled() && !parameters.dry_run)
      run_target(cycles, records);
    else
      for (unsigned int cycle = 0;
           cycle < parameters.verification.refinement_cycles;
           ++cycle)
        {
          if (parameters.verification.refinement_cycles > 1)
            pcout << "Cycle " << cycle << '\n';
          Cycle cy(cycle, comm);
          in_phase("building the meshes", [&] { build_bodies(cy); });
          in_phase("distributing the DoFs", [&] { build_system(cy); });
          in_phase("building the ties", [&] { build_ties(cy); });
          in_phase("checking the supports", [&] { check_supports(cy); });
          if (parameters.dry_run)
            {
              report_dry_run(cy);
              return;
            }
          in_phase("assembling the stiffness matrix",
                   [&] { assemble_system(cy); });
          if (parameters.statics)
            in_phase("the static analysis",
                     [&] { records.push_back(run_static(cy)); });
          if (parameters.modal)
            run_modal_analysis(cy);
          cy.json["phases"] = cy.phases;
          cycles.push_back(cy.json);
        }
    summary["cycles"] = cycles;
    if (!parameters.target.enabled())
      report_convergence(records);
    finish(records);
  }

  void
  Simulator::report_dry_run(Cycle &cy)
  {
    const ElasticSystem &system = *cy.system;
    const auto           spread = [&](const double x) {
      const double n = Utilities::MPI::n_mpi_processes(comm);
      return std::array<double, 3>{{Utilities::MPI::min(x, comm),
                                    Utilities::MPI::sum(x, comm) / n,
                                    Utilities::MPI::max(x, comm)}};
    };
    double cells = 0;
    for (const auto &body : cy.bodies)
      cells += body->triangulation->n_locally_owned_active_cells();
    const auto c = spread(cells);
    const auto d = spread(system.dof_map.locally_owned.n_elements());
    const auto t = spread(cy.ties ? cy.ties->lines.size() : 0);
    const auto m = spread(peak_memory_mb());
    Json       j;
    const auto line = [&](const std::string           &name,
                          const std::array<double, 3> &v) {
      pcout << "  " << name << " per rank: min " << num(v[0], 6) << ", mean "
            << num(v[1], 6) << ", max " << num(v[2], 6)
            << (v[1] > 0 ? " (max / mean " + num(v[2] / v[1], 3) + ")" : "")
            << '\n';
      Json e;
      e["min"]  = v[0];
      e["mean"] = v[1];
      e["max"]  = v[2];
      return e;
    };
    cy.plan                = make_solver_plan(system,
                               parameters.solver,
                               parameters.modes,
                               parameters.statics,
                               parameters.modal);
    const std::string &why = cy.plan.static_reason;
    pcout
      << "Dry run: the scene is built and checked, nothing is assembled or solved ("
      << Utilities::MPI::n_mpi_processes(comm) << " MPI rank"
      << (Utilities::MPI::n_mpi_processes(comm) > 1 ? "s" : "") << ")\n";
    j["cells"]    = line("cells", c);
    j["dofs"]     = line("DoFs", d);
    j["tie_rows"] = line("tie rows", t);
    if (cy.ties && !cy.ties->pairs.empty())
      {
        // each rank holds the master faces near its own slave faces
        const auto &surface = cy.ties->surface;
        j["master_faces"] = line("master faces", spread(surface.faces.size()));
        pcout << "    (of " << surface.n_near
              << " master faces near slave faces in all)\n";
        j["master_faces_near_slaves"] = surface.n_near;
      }
    // (not in test mode: the memory differs from machine to machine)
    if (!parameters.test_mode)
      j["peak_memory_mb"] = line("peak memory so far (MB)", m);
    if (parameters.statics)
      {
        using Method = SolverPlan::StaticMethod;
        const std::string solver =
          cy.plan.static_method == Method::direct ? "direct (Amesos_Mumps)" :
          cy.plan.static_method == Method::matrix_free_cg ? "matrix-free CG" :
                                                            "AMG-CG";
        pcout << "  static solve: " << solver
              << (why.empty() ? std::string() : " (" + why + ")") << '\n';
        j["static_solver"] = solver;
      }
    cy.json["dry_run"] = j;
    cy.json["phases"]  = cy.phases;
    Json cycles        = Json::array();
    cycles.push_back(cy.json);
    summary["cycles"]       = cycles;
    summary["dry_run"]      = true;
    summary["verification"] = "not run (dry run)";
    folder->write_summary(summary);
    folder.reset();
  }

  void
  Simulator::run_modal_analysis(Cycle &cy)
  {
    // the supports of the modes are the static ones at zero value
    if (parameters.statics)
      cy.system->make_constraints_homogeneous();
    // the static solve had the mixed formulation's saddle point: the
    // modes take Kbar, the pressure eliminated cell by cell
    if (cy.system->pressure)
      in_phase("assembling the stiffness matrix", [&] {
        cy.system->assemble();
        end_phase(cy.phases,
                  "Assemble stiffness (pressure eliminated)",
                  cy.timer);
      });
    in_phase("the modal analysis", [&] { run_modal(cy); });
  }

  void
  Simulator::in_phase(const std::string           &phase,
                      const std::function<void()> &work) const
  {
    // user-facing errors pass; anything else is named with its phase and
    // the likely cause (deal.II's messages keep their "Additional
    // information" only, not the file, line and stack of the check)
    set_exit_guard_phase(phase);
    try
      {
        work();
      }
    catch (const InputError &)
      {
        throw;
      }
    catch (const ComputationError &)
      {
        throw;
      }
    catch (const std::bad_alloc &)
      {
        throw OutOfMemoryError(
          phase,
          "out of memory on this rank.",
          "The scene needs more memory than the machine could give: use fewer "
          "cells or lower degrees, or more nodes (each rank holds its share).");
      }
    catch (const ExceptionBase &e)
      {
        std::string       what = e.what();
        const std::size_t info = what.find("Additional information:");
        if (info != std::string::npos)
          what = Utilities::trim(what.substr(info + 23));
        else
          what = Utilities::trim(what);
        throw PhaseError(
          phase,
          "deal.II reported: " + what,
          "This is not a problem meshtie checks for: please report the scene.");
      }
    catch (const std::exception &e)
      {
        throw PhaseError(
          phase,
          std::string(e.what()),
          "This is not a problem meshtie checks for: please report the scene.");
      }
    catch (...)
      {
        throw PhaseError(
          phase,
          "an exception of unknown type (Trilinos or a library below it).",
          "Please report the scene.");
      }
  }

  void
  Simulator::report_convergence(const std::vector<CycleRecord> &records)
  {
    // ---- convergence table
    if (records.size() > 1 &&
        !parameters.verification.exact_displacement.empty())
      {
        pcout
          << "Convergence:\n  cycle   DoFs        h            L2 error    rate   energy error  rate\n";
        Json conv = Json::array();
        for (unsigned int i = 0; i < records.size(); ++i)
          {
            std::ostringstream o;
            o << "  " << std::setw(5) << i << "   " << std::setw(10)
              << records[i].n_dofs << "  " << std::setw(11)
              << num(records[i].h, 4) << "  " << std::setw(10)
              << num(records[i].l2, 4) << "  ";
            Json j;
            j["dofs"]            = records[i].n_dofs;
            j["h"]               = records[i].h;
            j["relative_l2"]     = records[i].l2;
            j["relative_energy"] = records[i].energy;
            if (i > 0)
              {
                const double lh = std::log(records[i - 1].h / records[i].h);
                const double r2 =
                  std::log(records[i - 1].l2 / records[i].l2) / lh;
                const double re =
                  std::log(records[i - 1].energy / records[i].energy) / lh;
                o << std::fixed << std::setprecision(2) << std::setw(5) << r2
                  << "  " << std::defaultfloat << std::setw(12)
                  << num(records[i].energy, 4) << "  " << std::fixed
                  << std::setprecision(2) << std::setw(5) << re;
                j["l2_rate"]     = r2;
                j["energy_rate"] = re;
              }
            else
              o << "   --  " << std::setw(12) << num(records[i].energy, 4)
                << "     --";
            pcout << o.str() << '\n';
            conv.push_back(j);
          }
        summary["convergence"] = conv;
      }
  }

  void
  Simulator::finish(const std::vector<CycleRecord> &records)
  {
    if (!parameters.test_mode)
      timer_output.print_summary();
    // a failed verification is recorded, and the summary still written last
    std::string verification_failure;
    try
      {
        check_verification(records);
      }
    catch (const ComputationError &e)
      {
        verification_failure = e.what();
      }
    const VerificationParameters &v = parameters.verification;
    const bool                    asked =
      v.max_l2_error > 0 || v.max_energy_error > 0 || v.max_stress_error > 0 ||
      v.expected_l2_rate > 0 || v.expected_energy_rate > 0 ||
      !v.probe_references.empty() || !v.reference_frequencies.empty() ||
      !v.probe_stress_references.empty() || v.max_von_mises_deviation > 0 ||
      v.exact_volume > 0;
    summary["verification"] = !verification_failure.empty() ? "failed" :
                              asked                         ? "passed" :
                                                              "none";
    folder->write_summary(summary);
    folder.reset();
    if (!verification_failure.empty())
      throw VerificationError(
        verification_failure +
        (target_failure.empty() ? std::string() : "; and " + target_failure));
    if (!target_failure.empty())
      throw ComputationError(target_failure);
  }

  namespace
  {
    /** The last cycle's errors against their limits, the rates of the last
     * two against the expected ones: each failure a line of @p failures. */
    void
    check_errors_and_rates(const VerificationParameters              &v,
                           const std::vector<Simulator::CycleRecord> &records,
                           std::ostringstream                        &failures)
    {
      const Simulator::CycleRecord &last = records.back();
      if (v.max_l2_error > 0 && !(last.l2 <= v.max_l2_error))
        failures << "\n  relative L2 error " << num(last.l2, 4)
                 << " exceeds the limit " << v.max_l2_error;
      if (v.max_energy_error > 0 && !(last.energy <= v.max_energy_error))
        failures << "\n  relative energy error " << num(last.energy, 4)
                 << " exceeds the limit " << v.max_energy_error;
      if (v.max_stress_error > 0 && !(last.stress <= v.max_stress_error))
        failures << "\n  relative stress L2 error " << num(last.stress, 4)
                 << " exceeds the limit " << v.max_stress_error;
      if (records.size() >= 2)
        {
          const auto  &a  = records[records.size() - 2];
          const double lh = std::log(a.h / last.h);
          const double r2 = std::log(a.l2 / last.l2) / lh;
          const double re = std::log(a.energy / last.energy) / lh;
          if (v.expected_l2_rate > 0 &&
              !(std::abs(r2 - v.expected_l2_rate) <= v.rate_tolerance))
            failures << "\n  L2 rate " << num(r2, 3) << " is not within "
                     << v.rate_tolerance << " of the expected "
                     << v.expected_l2_rate;
          if (v.expected_energy_rate > 0 &&
              !(std::abs(re - v.expected_energy_rate) <= v.rate_tolerance))
            failures << "\n  energy rate " << num(re, 3) << " is not within "
                     << v.rate_tolerance << " of the expected "
                     << v.expected_energy_rate;
        }
    }

    /** The probes against 'Reference probe displacements' and '... stresses'
     * (each deviation printed; each failure a line of @p failures). Probes
     * are numbered from 1, as 'Quantity = probe N' of the target mode. */
    void
    check_probes(const ConditionalOStream     &pcout,
                 const VerificationParameters &v,
                 const Simulator::CycleRecord &last,
                 std::ostringstream           &failures)
    {
      // deviations below 100 x the solve's accuracy (at least 1e-8) are its
      // noise
      const double noise = std::max(1e-8, 100 * last.solve_accuracy);
      for (unsigned int i = 0; i < v.probe_references.size(); ++i)
        {
          const Tensor<1, 3> &ref = v.probe_references[i];
          if (!last.probe_found[i])
            {
              failures << "\n  probe " << i + 1 << " lies outside every body";
              continue;
            }
          const double dev = (last.probes[i] - ref).norm() / ref.norm();
          pcout << "Probe " << i + 1 << " vs reference " << vec(ref, ref.norm())
                << ": relative deviation "
                << (default_digits() < 7 && dev <= v.probe_tolerance ?
                      "within " + num(v.probe_tolerance) :
                      num_or_below(dev, noise, 3))
                << '\n';
          if (!(dev <= v.probe_tolerance))
            // (components below 1e-10 of the larger of both print as 0:
            // round-off)
            failures << "\n  probe " << i + 1 << " displacement "
                     << vec(last.probes[i],
                            std::max(last.probes[i].norm(), ref.norm()))
                     << " deviates from the reference " << vec(ref) << " by "
                     << num(dev, 3) << " (relative), more than "
                     << v.probe_tolerance;
        }
      for (unsigned int i = 0; i < v.probe_stress_references.size(); ++i)
        {
          const SymmetricTensor<2, 3> &ref = v.probe_stress_references[i];
          if (!last.probe_found[i])
            {
              if (v.probe_references.empty())
                failures << "\n  probe " << i + 1 << " lies outside every body";
              continue;
            }
          const double dev = (last.probe_stress[i] - ref).norm() / ref.norm();
          pcout << "Probe " << i + 1
                << " stress vs reference: relative deviation "
                << num_or_below(dev, noise, 3) << '\n';
          if (!(dev <= v.stress_reference_tolerance))
            failures << "\n  probe " << i + 1
                     << " stress deviates from 'Reference probe stresses' by "
                     << num(dev, 3)
                     << " (relative), more than 'Stress reference tolerance' = "
                     << v.stress_reference_tolerance;
        }
    }
  } // namespace

  void
  Simulator::check_verification(const std::vector<CycleRecord> &records) const
  {
    const VerificationParameters &v = parameters.verification;
    std::ostringstream            failures;
    if (v.exact_volume > 0 && !(volume_deviation <= v.volume_tolerance))
      failures << "\n  the volume deviates from 'Exact volume' by "
               << num(volume_deviation, 3)
               << " (relative), more than 'Volume tolerance' = "
               << v.volume_tolerance;
    if (records.empty())
      {
        if (!failures.str().empty())
          throw VerificationError(
            "verification failed (subsection Verification):" + failures.str());
        return;
      }
    const CycleRecord &last = records.back();
    check_errors_and_rates(v, records, failures);
    check_probes(pcout, v, last, failures);
    if (v.max_von_mises_deviation > 0 &&
        !(last.von_mises_deviation <= v.max_von_mises_deviation))
      failures
        << "\n  a body's largest von Mises stress deviates from the exact one at its "
           "point by "
        << num(last.von_mises_deviation, 3)
        << " (relative), more than 'Maximum von "
           "Mises deviation' = "
        << v.max_von_mises_deviation;
    if (!target_verification_failure.empty())
      failures << "\n  " << target_verification_failure;
    if (!failures.str().empty())
      throw VerificationError("verification failed (subsection Verification):" +
                              failures.str());
    if (v.max_l2_error > 0 || v.max_energy_error > 0 ||
        v.max_stress_error > 0 || v.expected_l2_rate > 0 ||
        v.exact_volume > 0 || v.expected_energy_rate > 0 ||
        !v.probe_references.empty() || !v.probe_stress_references.empty() ||
        v.max_von_mises_deviation > 0)
      pcout << "Verification: passed\n";
  }
} // namespace meshtie
