#include <deal.II/base/mpi.h>
#include <deal.II/base/revision.h>
#include <deal.II/base/utilities.h>
#include <deal.II/base/data_out_base.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/output/field_output.h>
#include <meshtie/output/output_folder.h>
#include <meshtie/output/postprocess.h>
#include <meshtie/output/tie_diagnostics.h>
#include <meshtie/scene/body.h>
#include <meshtie/simulator.h>
#include <meshtie/output/modal_postprocess.h>
#include <meshtie/solvers/modal_solver.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/elastic_system.h>
#include <meshtie/system/rigid_modes.h>
#include <meshtie/ties/ties.h>

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>

namespace meshtie
{
  namespace
  {
    Json
    json_vec(const Tensor<1, 3> &v)
    {
      Json a = Json::array();
      for (unsigned int d = 0; d < 3; ++d)
        a.push_back(v[d]);
      return a;
    }

    double
    peak_memory_mb()
    {
      Utilities::System::MemoryStats stats;
      Utilities::System::get_memory_stats(stats);
      return stats.VmHWM / 1024.;
    }
  } // namespace

  Simulator::Simulator(const Parameters &parameters_, ParameterHandler &prm_, const MPI_Comm comm_)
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
    folder = std::make_unique<OutputFolder>(parameters.output.directory, parameters.input_file, comm);
    // (not in test mode: it depends on what the folder held, not on the scene)
    if (!folder->cleanup_note().empty() && !parameters.test_mode)
      pcout << folder->cleanup_note() << '\n';
    std::ostringstream original, all;
    {
      std::ifstream in(parameters.input_file);
      original << in.rdbuf();
    }
    prm.print_parameters(all, ParameterHandler::PRM);
    folder->write("original.prm", original.str());
    folder->write("parameters.prm", all.str());
  }

  void
  Simulator::end_phase(Json &phases, const std::string &name, Timer &timer)
  {
    const double t    = timer.wall_time();
    const double peak = Utilities::MPI::max(peak_memory_mb(), comm);
    const double sum  = Utilities::MPI::sum(peak_memory_mb(), comm);
    Json         p;
    p["phase"]                 = name;
    p["wall_time_s"]           = t;
    p["peak_memory_mb_max_rank"] = peak;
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
        pcout << "# meshtie " << MESHTIE_VERSION << " | deal.II " << DEAL_II_PACKAGE_VERSION
#ifdef DEBUG
              << " | Debug"
#else
              << " | Release"
#endif
              << " | " << n_ranks << " MPI rank" << (n_ranks > 1 ? "s" : "") << '\n'
              << "# input: " << parameters.input_file << '\n';
      }
    write_input_copies();
    summary["meshtie_version"] = MESHTIE_VERSION;
    summary["deal.II_version"] = DEAL_II_PACKAGE_VERSION;
    summary["mpi_ranks"]       = n_ranks;
    summary["input"]           = parameters.input_file;
    Json cycles                = Json::array();

    std::vector<CycleRecord> records;
    for (unsigned int cycle = 0; cycle < parameters.verification.refinement_cycles; ++cycle)
      {
        Json  c;
        Json  phases = Json::array();
        Timer timer(comm, true);
        if (parameters.verification.refinement_cycles > 1)
          pcout << "Cycle " << cycle << '\n';

        // ---- scene
        std::vector<std::unique_ptr<Body>> bodies;
        try
          {
            TimerOutput::Scope scope(timer_output, "Build meshes");
            for (unsigned int b = 0; b < parameters.bodies.size(); ++b)
              {
                const BodyParameters &bp = parameters.bodies[b];
                bodies.push_back(std::make_unique<Body>(
                  bp, parameters.material_of(bp), b, cycle, comm));
                // every boundary id named in a condition must exist in the mesh
                const auto ids = bodies.back()->boundary_ids();
                for (const auto &bc : bp.boundary_conditions)
                  for (const auto id : bc.boundary_ids)
                    if (std::find(ids.begin(), ids.end(), id) == ids.end())
                      {
                        std::string have;
                        for (const auto i : ids)
                          have += (have.empty() ? "" : ", ") + std::to_string(i);
                        throw InputError("Body '" + bp.name + "', condition '" + bc.name +
                                         "': the mesh has no boundary id " +
                                         std::to_string(id) + "; its boundary ids are " +
                                         have + ". Fix 'Boundary ids' in subsection "
                                         "'Boundary condition " + bc.name + "'.");
                      }
                // and every id named in 'Contact surfaces'
                const auto surface = parameters.contact.surfaces.find(bp.name);
                if (surface != parameters.contact.surfaces.end())
                  for (const auto id : surface->second)
                    if (std::find(ids.begin(), ids.end(), id) == ids.end())
                      {
                        std::string have;
                        for (const auto i : ids)
                          have += (have.empty() ? "" : ", ") + std::to_string(i);
                        throw InputError("Subsection Contact, entry 'Contact surfaces': body '" +
                                         bp.name + "' has no boundary id " + std::to_string(id) +
                                         "; its boundary ids are " + have +
                                         ". Name ids the body has (nothing would be tied "
                                         "there).");
                      }
              }
          }
        catch (const InputError &e)
          {
            throw InputError("in parameter file '" + parameters.input_file + "': " + e.what());
          }
        end_phase(phases, "Build meshes", timer);

        ElasticSystem system(bodies, parameters, comm);
        {
          TimerOutput::Scope scope(timer_output, "Distribute DoFs");
          system.setup_dofs();
        }
        end_phase(phases, "Distribute DoFs", timer);
        Json jbodies = Json::array();
        double h_max = 0;
        for (const auto &body : bodies)
          {
            double h = 0;
            for (const auto &cell : body->triangulation->active_cell_iterators())
              if (cell->is_locally_owned())
                h = std::max(h, cell->diameter());
            h_max = std::max(h_max, Utilities::MPI::max(h, comm));
            pcout << "Body " << body->parameters.name << ": " << body->n_cells()
                  << " cells, p = " << body->parameters.fe_degree << ", mapping Q"
                  << body->parameters.effective_mapping_degree() << ", "
                  << body->dof_handler.n_dofs() << " DoFs\n";
            // pure displacement elements lock as nu -> 1/2: volumetric strain
            // is over-constrained at low order (measured: p = 2 at nu = 0.499
            // needs 17 x the AMG-CG iterations of nu = 0.3 as well)
            if (cycle == 0 && body->material.poissons_ratio > 0.49 &&
                body->parameters.fe_degree <= 2)
              pcout << "Warning: body " << body->parameters.name << " is nearly incompressible (nu = "
                    << body->material.poissons_ratio << ") with p = " << body->parameters.fe_degree
                    << ": displacement elements of low order lock (too stiff, stresses "
                       "oscillate). Use 'Polynomial degree' 3 or more there, and expect many more "
                       "AMG-CG iterations than for nu = 0.3.\n";
            Json jb;
            jb["name"]           = body->parameters.name;
            jb["cells"]          = static_cast<unsigned long long>(body->n_cells());
            jb["degree"]         = body->parameters.fe_degree;
            jb["mapping_degree"] = body->parameters.effective_mapping_degree();
            jb["dofs"]           = static_cast<unsigned long long>(body->dof_handler.n_dofs());
            jbodies.push_back(jb);
          }
        c["bodies"] = jbodies;
        {
          TimerOutput::Scope scope(timer_output, "Build constraints");
          system.setup_dirichlet(parameters.modal);
        }
        end_phase(phases, "Build constraints", timer);

        // ---- ties
        Ties ties(bodies, system.dof_map, parameters.contact, comm);
        if (bodies.size() > 1)
          {
            TimerOutput::Scope scope(timer_output, "Build ties");
            try
              {
                ties.build([&system](const types::global_dof_index i) {
                  return system.dirichlet.is_constrained(i);
                });
              }
            catch (const InputError &e)
              {
                throw InputError("in parameter file '" + parameters.input_file + "': " +
                                 e.what());
              }
          }
        if (parameters.contact.adjust_slave_nodes && !ties.pairs.empty())
          {
            // move every tied slave node onto its projection
            for (unsigned int b = 0; b < bodies.size(); ++b)
              {
                bool is_slave = false;
                for (const auto &p : ties.pairs)
                  is_slave = is_slave || p.slave == b;
                if (!is_slave)
                  continue;
                LinearAlgebra::distributed::Vector<double> shift(bodies[b]->locally_owned_dofs,
                                                                 bodies[b]->locally_relevant_dofs,
                                                                 comm);
                for (const auto &node : ties.nodes)
                  if (node.body == b && node.tied)
                    for (unsigned int c = 0; c < 3; ++c)
                      shift(system.dof_map.owned_to_local(b, node.dofs[c])) =
                        node.projection.point[c] - node.position[c];
                bodies[b]->move_nodes(shift);
              }
            system.compute_nodal_data();
            for (auto &node : ties.nodes)
              if (node.tied)
                {
                  node.position   = node.projection.point;
                  node.signed_gap = 0;
                }
          }
        end_phase(phases, "Build ties", timer);
        {
          TimerOutput::Scope scope(timer_output, "Build constraints");
          system.setup_constraints(ties.lines);
        }
        end_phase(phases, "Merge constraints", timer);
        Json jties = Json::array();
        for (const auto &tp : ties.pairs)
          {
            const std::string pair_name =
              bodies[tp.slave]->parameters.name + ":" + bodies[tp.master]->parameters.name;
            pcout << "Tie " << pair_name << " (slave:master): " << tp.tied << " of "
                  << tp.contact_nodes << " contact nodes tied";
            if (tp.untied > 0)
              pcout << ", " << tp.untied << " untied";
            if (tp.reversed)
              pcout << " (the denser side is master here: the other orientation would "
                       "close a cycle of ties)";
            if (tp.dropped_constrained > 0)
              pcout << ", " << tp.dropped_constrained << " slave DoFs kept their Dirichlet condition";
            // gaps below 1e-12 of the assembly size are round-off
            const double lscale = 2 * assembly_extent(system).second;
            pcout << ", max gap " << num(tp.max_gap < 1e-12 * lscale ? 0. : tp.max_gap, 3)
                  << ", max overlap "
                  << num(tp.max_overlap < 1e-12 * lscale ? 0. : tp.max_overlap, 3) << '\n';
            if (tp.master_density > 2 * tp.slave_density)
              pcout << "Warning: tie " << pair_name << ": the slave is coarser than its master ("
                    << num(tp.master_density / tp.slave_density, 3)
                    << " times fewer face DoFs per length)"
                    << (parameters.contact.method == ContactParameters::Method::mortar ?
                          "; mortar ties stay consistent, but the finer side as slave is more "
                          "accurate.\n" :
                          "; node-to-face ties with a coarser slave do not converge. Let the "
                          "denser body be the slave, or use 'Tie method = mortar'.\n");
            if (parameters.contact.method == ContactParameters::Method::mortar)
              pcout << "Tie " << pair_name << " mortar integration: " << tp.mortar_faces
                    << " slave faces, covered area " << num(tp.mortar_area, 6) << '\n';
            if (tp.untied > 0)
              {
                // up to five of them, from all ranks
                std::vector<Point<3>> mine;
                for (const auto &node : ties.nodes)
                  if (!node.tied && node.body == tp.slave && mine.size() < 5)
                    mine.push_back(node.position);
                std::vector<Point<3>> some;
                for (const auto &list : Utilities::MPI::all_gather(comm, mine))
                  for (const auto &x : list)
                    if (some.size() < 5)
                      some.push_back(x);
                pcout << "Warning: " << tp.untied << " slave nodes of body "
                      << bodies[tp.slave]->parameters.name << " lie near body "
                      << bodies[tp.master]->parameters.name
                      << " but found no master face within the tolerances (nearest inside projection "
                      << num(tp.max_untied_distance, 3) << " away); they are not tied";
                if (tp.unconverged > 0)
                  pcout << " (" << tp.unconverged
                        << " of them because the closest-point projection on a nearby master "
                           "face did not converge: please report this scene)";
                pcout << ". At:";
                for (const auto &x : some)
                  pcout << " (" << vec(x) << ")";
                pcout << (tp.untied > some.size() ? " ...\n" : "\n");
              }
            Json j;
            j["slave"]                       = bodies[tp.slave]->parameters.name;
            j["master"]                      = bodies[tp.master]->parameters.name;
            j["slave_face_density"]          = tp.slave_density;
            j["master_face_density"]         = tp.master_density;
            j["contact_nodes"]               = tp.contact_nodes;
            j["tied_nodes"]                  = tp.tied;
            j["untied_nodes"]                = tp.untied;
            j["unconverged_projections"]     = tp.unconverged;
            j["dropped_dofs_with_dirichlet"] = tp.dropped_constrained;
            j["max_gap"]                     = tp.max_gap;
            j["max_overlap"]                 = tp.max_overlap;
            j["reversed_to_avoid_cycle"]     = tp.reversed;
            j["method"] = parameters.contact.method == ContactParameters::Method::mortar ?
                            "mortar" :
                            "node-to-face";
            if (parameters.contact.method == ContactParameters::Method::mortar)
              {
                j["mortar_slave_faces"]  = tp.mortar_faces;
                j["mortar_covered_area"] = tp.mortar_area;
              }
            jties.push_back(j);
          }
        if (ties.mortar_weak_nodes + ties.mortar_dropped_segments + ties.mortar_singular > 0)
          pcout << "Warning: mortar ties: " << ties.mortar_weak_nodes
                << " slave DoFs of tied nodes left free (their faces are covered by less than "
                   "1 % of their shape function's integral, or not at all), "
                << ties.mortar_dropped_segments
                << " overlap segments dropped (a point farther from its master face than "
                   "three gap tolerances, or a projection that did not converge), "
                << ties.mortar_singular
                << " face systems left out (slivers of coverage). The ties stay consistent; "
                   "check the contact region if these are many.\n";

        const unsigned long long n_dofs = system.dof_map.n_dofs();
        pcout << "Total DoFs: " << n_dofs
              << ", constrained: " << system.n_dirichlet_constraints << " Dirichlet, "
              << system.n_tie_constraints << " tie\n";
        c["dofs"]                        = n_dofs;
        c["constrained_dofs_dirichlet"]  = static_cast<unsigned long long>(system.n_dirichlet_constraints);
        c["constrained_dofs_tie"]        = static_cast<unsigned long long>(system.n_tie_constraints);
        c["ties"]                        = jties;
        Json jties_results               = Json::array();
        for (unsigned int i = 0; i < ties.pairs.size(); ++i)
          jties_results.push_back(Json::object());

        // ---- supports
        unsigned int expected_rigid_modes = 0;
        {
          TimerOutput::Scope        scope(timer_output, "Check supports");
          const auto free = find_unsupported_groups(system, ties.groups());
          for (const auto &g : free)
            expected_rigid_modes += g.free_modes.size();
          if (!free.empty() && parameters.modal)
            {
              pcout << "Supports: " << expected_rigid_modes
                    << " rigid-body motions are free (expected as zero-frequency modes):";
              for (const auto &g : free)
                {
                  pcout << " [" << (g.bodies.size() > 1 ? "tied bodies" : "body");
                  for (const auto b : g.bodies)
                    pcout << ' ' << bodies[b]->parameters.name;
                  pcout << ": " << g.free_modes.size() << "]";
                }
              pcout << '\n';
            }
          else if (!free.empty())
            {
              std::ostringstream o;
              o << "the scene is not held against rigid-body motion, so the "
                   "static problem has no unique solution:";
              for (const auto &g : free)
                {
                  o << "\n  " << (g.bodies.size() > 1 ? "tied bodies" : "body");
                  for (const auto b : g.bodies)
                    o << " '" << bodies[b]->parameters.name << "'";
                  o << " can move freely (" << g.free_modes.size() << " mode"
                    << (g.free_modes.size() > 1 ? "s" : "") << "):";
                  for (unsigned int m = 0; m < g.free_modes.size(); ++m)
                    o << (m ? "," : "") << ' ' << g.free_modes[m];
                  if (g.bodies.size() == 1 && bodies.size() > 1)
                    o << "\n  (it is tied to no other body: no boundary of another body lies "
                         "within the gap tolerance of subsection Contact)";
                }
              o << "\nAdd 'fixed' or 'displacement' boundary conditions that "
                   "suppress these motions.";
              throw InputError(o.str());
            }
          else
            pcout << "Supports: every " << (ties.pairs.empty() ? "body" : "group of tied bodies")
                  << " is held against all 6 rigid-body motions\n";
        }
        end_phase(phases, "Check supports", timer);

        {
          TimerOutput::Scope scope(timer_output, "Setup matrix");
          system.setup_matrix();
        }
        end_phase(phases, "Setup matrix", timer);
        {
          TimerOutput::Scope scope(timer_output, "Assemble stiffness");
          system.assemble();
        }
        end_phase(phases, "Assemble stiffness", timer);
        {
          // loads and geometry that double precision cannot carry: an infinite,
          // NaN or overflowing traction, pressure, body force or prescribed
          // displacement, or a scene so small or large that its element
          // integrals overflow
          const double f_norm = system.rhs.l2_norm(), k_norm = system.matrix.frobenius_norm();
          if (!std::isfinite(k_norm) || !(k_norm > 0))
            throw InputError(
              "in parameter file '" + parameters.input_file +
              "': the stiffness matrix has " + (std::isfinite(k_norm) ? "no nonzero entries" : "entries "
              "that are infinite or NaN") + ". Check that Young's moduli and the scene's size are finite numbers that double "
              "precision can square (lengths between about 1e-100 and 1e100).");
          if (!std::isfinite(f_norm) || f_norm > 1e200 * std::max(k_norm, 1e-300))
            throw InputError("in parameter file '" + parameters.input_file +
                             "': the load vector is infinite, NaN or beyond what a solve can "
                             "carry (" + (std::isfinite(f_norm) ? "norm " + num(f_norm, 3) :
                                                                  std::string("not finite")) +
                             "): a traction, pressure, body force, gravity or prescribed "
                             "displacement evaluates to inf or NaN, or is near the largest "
                             "double (1e308). Check the expressions of the loads.");
        }
        const unsigned long long nnz = system.matrix.n_nonzero_elements();
        c["matrix_nonzeros"]         = nnz;
        if (parameters.modal)
          {
            run_modal(system, ties, expected_rigid_modes, c, phases, timer);
            c["phases"] = phases;
            cycles.push_back(c);
            continue;
          }

        TrilinosWrappers::MPI::Vector solution;
        SolveStatistics               stats;
        {
          TimerOutput::Scope scope(timer_output, "Solve static");
          stats = solve_static(system, parameters.solver, solution);
        }
        end_phase(phases, "Solve static", timer);
        {
          const unsigned int bound = parameters.verification.max_solver_iterations;
          pcout << "Solver: " << stats.method;
          if (parameters.test_mode)
            {
              // counts and residuals change with the processor: print what
              // the run checked, not the digits
              if (stats.iterations > 0 && bound > 0)
                pcout << ", iterations within " << bound;
              if (stats.at_roundoff_floor)
                pcout << ", relative residual at the round-off floor of f - K u\n";
              else
                pcout << ", relative residual below " << num(parameters.solver.tolerance) << '\n';
            }
          else
            {
              if (stats.iterations > 0)
                pcout << ", " << stats.iterations << " iterations";
              if (stats.refinement_steps > 0)
                pcout << ", " << stats.refinement_steps
                      << (stats.iterative ? " restarts on the true residual" :
                                            " steps of iterative refinement");
              pcout << ", relative residual " << num_or_below(stats.relative_residual, 1e-12, 2)
                    << '\n';
            }
          default_digits() = 7;
          if (stats.at_roundoff_floor && parameters.test_mode)
            {
              // the figures are accurate to about the residual's digits
              default_digits() = static_cast<unsigned int>(std::min(
                7., std::max(3., std::floor(-std::log10(stats.relative_residual)) - 1)));
              pcout << "Figures below print with " << default_digits()
                    << " significant digits (the accuracy the solve reached)\n";
            }
          if (stats.at_roundoff_floor)
            pcout << "Warning: the relative residual "
                  << (parameters.test_mode ? std::string("") :
                                             num(stats.relative_residual, 2) + " ")
                  << "stays above 'Tolerance' = " << parameters.solver.tolerance
                  << " because evaluating f - K u in double precision loses that much: the "
                     "terms |K||u| are "
                  << (parameters.test_mode ? std::string("far") :
                                             num(stats.roundoff_floor / 1e-14, 2) + " times")
                  << " larger than f (a badly conditioned stiffness matrix: thin parts, "
                     "stiffness contrasts). The solution is as accurate as the matrix allows.\n";
          if (bound > 0 && stats.iterations > bound)
            throw ComputationError(
              "verification failed (subsection Verification): the static solver needed " +
              std::to_string(stats.iterations) + " iterations, more than 'Maximum solver "
              "iterations' = " + std::to_string(bound) + ".");
        }
        {
          Json js;
          js["method"]            = stats.method;
          js["iterations"]        = stats.iterations;
          js["relative_residual"] = stats.relative_residual;
          js["refinement_steps"]  = stats.refinement_steps;
          js["tolerance"]         = parameters.solver.tolerance;
          js["setup_time_s"]      = stats.setup_time;
          js["solve_time_s"]      = stats.solve_time;
          js["spmv_time_s"]       = stats.spmv_time;
          if (stats.iterations > 0 && stats.spmv_time > 0)
            js["cg_iteration_in_spmv"] = stats.solve_time / stats.iterations / stats.spmv_time;
          if (stats.aggregation_threshold > 0)
            js["aggregation_threshold"] = stats.aggregation_threshold;
          c["solver"] = js;
        }

        // ---- results
        std::vector<LinearAlgebra::distributed::Vector<double>> u(bodies.size());
        StaticResults                                           res;
        {
          TimerOutput::Scope scope(timer_output, "Postprocess");
          for (unsigned int b = 0; b < bodies.size(); ++b)
            system.extract_body_vector(solution, b, u[b]);
          res = evaluate_static(system, u, ties.lines, parameters);
        }
        end_phase(phases, "Postprocess", timer);

        pcout << "Max |u| = " << num(res.max_displacement) << " in body "
              << bodies[res.max_body]->parameters.name << '\n';
        // stiffness scales: E max|u| L (force) and E max|u|^2 L (energy)
        double e_max = 0;
        for (const auto &body : bodies)
          e_max = std::max(e_max, body->material.youngs_modulus);
        const double length = 2 * assembly_extent(system).second;
        const double stiff_force = e_max * res.max_displacement * length;
        if (res.strain_energy < 1e-12 * stiff_force * res.max_displacement)
          pcout << "Strain energy = 0 (below 1e-12 E max|u|^2 L: round-off)\n";
        else
          pcout << "Strain energy = " << num(res.strain_energy) << '\n';
        const double force_scale = std::max(res.force_scale, stiff_force);
        pcout << "Applied force = " << vec(res.applied_force, force_scale) << '\n';
        Json jr;
        jr["max_displacement"]      = res.max_displacement;
        jr["max_displacement_body"] = bodies[res.max_body]->parameters.name;
        jr["max_displacement_at"]   = json_vec(res.max_point);
        jr["strain_energy"]         = res.strain_energy;
        jr["applied_force"]         = json_vec(res.applied_force);
        Json jreact                 = Json::array();
        for (const auto &rf : res.reactions)
          {
            pcout << "Reaction " << bodies[rf.body]->parameters.name << "/" << rf.condition
                  << " = " << vec(rf.force, force_scale) << '\n';
            Json j;
            j["body"]      = bodies[rf.body]->parameters.name;
            j["condition"] = rf.condition;
            j["force"]     = json_vec(rf.force);
            jreact.push_back(j);
          }
        jr["reactions"] = jreact;
        if (!res.reactions.empty())
          {
            // relative to the loads and reactions, or to 1e-6 of the
            // stiffness scale E max|u| L when both are at round-off level
            // (prescribed rigid motions)
            const double balance_scale = std::max(res.force_scale, 1e-6 * stiff_force);
            const double balance =
              balance_scale > 0 ? res.force_balance * res.force_scale / balance_scale : 0.;
            // the reactions are the residual of the unconstrained system with
            // the ties' share passed on, so they balance up to the solver's
            // accuracy: anything worse is a wrong answer, not a figure
            const double limit =
              std::max(1e-8, 100 * std::max(parameters.solver.tolerance, stats.relative_residual));
            // at the round-off floor the imbalance is round-off too: a bound
            // (at the round-off floor in test mode the figure is round-off:
            // say that it was checked against the floor, not its digits)
            if (stats.at_roundoff_floor && parameters.test_mode && balance <= limit)
              pcout << "Force balance (relative) = within 100 x the relative residual\n";
            else
              pcout << "Force balance (relative) = " << num_or_below(balance, 1e-8, 2) << '\n';
            jr["force_balance_relative"] = balance;
            if (!(balance <= limit))
              {
                std::ostringstream o;
                o << "the reactions do not balance the applied loads: relative imbalance "
                  << num(balance, 3) << " (limit " << limit << "). Applied force "
                  << vec(res.applied_force, force_scale) << "; reactions:";
                for (const auto &rf : res.reactions)
                  o << "\n  " << bodies[rf.body]->parameters.name << "/" << rf.condition
                    << " = " << vec(rf.force, force_scale);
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
                pcout << "Probe " << vec(pv.point) << " in body "
                      << bodies[pv.body]->parameters.name << ": u = " << vec(pv.displacement, res.max_displacement)
                      << '\n';
                j["body"]         = bodies[pv.body]->parameters.name;
                j["displacement"] = json_vec(pv.displacement);
              }
            else
              pcout << "Probe " << vec(pv.point) << ": outside every body\n";
            jprobes.push_back(j);
          }
        jr["probes"] = jprobes;
        c["results"] = jr;

        // ---- how well the ties hold
        if (!ties.pairs.empty())
          {
            TimerOutput::Scope            scope(timer_output, "Tie diagnostics");
            TrilinosWrappers::MPI::Vector ghosted(system.dof_map.locally_owned,
                                                  tie_evaluation_dofs(system, ties),
                                                  comm);
            ghosted          = solution;
            const auto jumps = evaluate_tie_jumps(
              system, ties, ghosted, u, parameters.contact.rigid_correction);
            const double umax = std::max(res.max_displacement, 1e-300);
            for (unsigned int i = 0; i < jumps.size(); ++i)
              {
                const auto &j = jumps[i];
                const auto &tp = ties.pairs[i];
                pcout << "Tie " << bodies[tp.slave]->parameters.name << ":"
                      << bodies[tp.master]->parameters.name
                      << " jumps / max |u|: at slave nodes "
                      << num_or_below(j.max_node_jump / umax, 1e-10, 2)
                      << " (without the offset rotation "
                      << num_or_below(j.max_node_jump_plain / umax, 1e-10, 2)
                      << "), between nodes " << num_or_below(j.max_between_jump / umax, 1e-10, 2)
                      << '\n';
                // tractions at round-off level (a strain-free state) are noise
                double e_max = 0;
                for (const auto &body : bodies)
                  e_max = std::max(e_max, body->material.youngs_modulus);
                const double stress_scale =
                  e_max * res.max_displacement / (2 * assembly_extent(system).second);
                if (j.max_traction <= 1e-8 * stress_scale)
                  pcout << "Tie " << bodies[tp.slave]->parameters.name << ":"
                        << bodies[tp.master]->parameters.name
                        << " traction jump: not measured (slave tractions at round-off level)\n";
                else if (j.max_traction > 0)
                  pcout << "Tie " << bodies[tp.slave]->parameters.name << ":"
                        << bodies[tp.master]->parameters.name
                        << " traction jump / max slave traction: max "
                        << num_or_below(j.max_traction_jump / j.max_traction, 1e-10, 3)
                        << ", rms "
                        << num_or_below(j.rms_traction_jump / j.max_traction, 1e-10, 3) << " ("
                        << j.n_points << " points)\n";
                Json &jt = jties_results[i];
                jt["max_node_jump"]            = j.max_node_jump;
                jt["max_node_jump_no_offset"]  = j.max_node_jump_plain;
                jt["max_jump_between_nodes"]   = j.max_between_jump;
                jt["max_traction_jump"]        = j.max_traction_jump;
                jt["rms_traction_jump"]        = j.rms_traction_jump;
                jt["max_slave_traction"]       = j.max_traction;
                jt["traction_points"]          = j.n_points;
              }
          }
        end_phase(phases, "Tie diagnostics", timer);
        c["tie_results"] = jties_results;

        CycleRecord rec;
        rec.h      = h_max;
        rec.n_dofs = n_dofs;
        for (const auto &pv : res.probes)
          {
            rec.probes.push_back(pv.displacement);
            rec.probe_found.push_back(pv.found);
          }
        if (res.has_exact)
          {
            rec.l2     = res.l2_norm > 0 ? res.l2_error / res.l2_norm : res.l2_error;
            // floor: 1e-3 of the energy of a strain max|u| / L, so that a
            // (nearly) strain-free exact field does not amplify round-off
            const double energy_ref = std::max(res.energy_norm, 1e-3 * res.energy_scale);
            rec.energy = energy_ref > 0 ? res.energy_error / energy_ref : res.energy_error;
            const double stress_ref = std::max(res.stress_norm, 1e-3 * res.stress_scale);
            rec.stress = stress_ref > 0 ? res.stress_error / stress_ref : res.stress_error;
            pcout << "Error vs exact: relative L2 = " << num_or_below(rec.l2, 1e-8, 4)
                  << ", relative energy = " << num_or_below(rec.energy, 1e-8, 4)
                  << ", relative stress L2 = " << num_or_below(rec.stress, 1e-8, 4) << '\n';
            Json je;
            je["relative_l2"]     = rec.l2;
            je["relative_energy"] = rec.energy;
            je["relative_stress_l2"] = rec.stress;
            je["h"]               = rec.h;
            c["errors"]           = je;
          }
        records.push_back(rec);

        // ---- graphics
        if (!parameters.test_mode && (parameters.output.write_vtu || parameters.output.write_hdf5))
          {
            TimerOutput::Scope scope(timer_output, "Output");
            const auto         files = write_static_fields(system, u, ties, parameters.output, cycle);
            Json               jf    = Json::array();
            for (const auto &f : files)
              jf.push_back(f);
            c["graphics"] = jf;
          }
        end_phase(phases, "Output", timer);
        if (!parameters.test_mode)
          {
            pcout << "Cost: " << n_dofs << " DoFs, " << nnz << " nonzeros";
            pcout << ", peak memory " << num(Utilities::MPI::max(peak_memory_mb(), comm), 4)
                  << " MB/rank\n";
          }
        c["phases"] = phases;
        cycles.push_back(c);
      }
    summary["cycles"] = cycles;

    // ---- convergence table
    if (records.size() > 1 && !parameters.verification.exact_displacement.empty())
      {
        pcout << "Convergence:\n  cycle   DoFs        h            L2 error    rate   energy error  rate\n";
        Json conv = Json::array();
        for (unsigned int i = 0; i < records.size(); ++i)
          {
            std::ostringstream o;
            o << "  " << std::setw(5) << i << "   " << std::setw(10) << records[i].n_dofs
              << "  " << std::setw(11) << num(records[i].h, 4) << "  " << std::setw(10)
              << num(records[i].l2, 4) << "  ";
            Json j;
            j["dofs"]            = records[i].n_dofs;
            j["h"]               = records[i].h;
            j["relative_l2"]     = records[i].l2;
            j["relative_energy"] = records[i].energy;
            if (i > 0)
              {
                const double lh = std::log(records[i - 1].h / records[i].h);
                const double r2 = std::log(records[i - 1].l2 / records[i].l2) / lh;
                const double re = std::log(records[i - 1].energy / records[i].energy) / lh;
                o << std::fixed << std::setprecision(2) << std::setw(5) << r2 << "  "
                  << std::defaultfloat << std::setw(12) << num(records[i].energy, 4) << "  "
                  << std::fixed << std::setprecision(2) << std::setw(5) << re;
                j["l2_rate"]     = r2;
                j["energy_rate"] = re;
              }
            else
              o << "   --  " << std::setw(12) << num(records[i].energy, 4) << "     --";
            pcout << o.str() << '\n';
            conv.push_back(j);
          }
        summary["convergence"] = conv;
      }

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
    {
      const VerificationParameters &v = parameters.verification;
      const bool asked = v.max_l2_error > 0 || v.max_energy_error > 0 || v.max_stress_error > 0 ||
                         v.expected_l2_rate > 0 || v.expected_energy_rate > 0 ||
                         !v.probe_references.empty() || !v.reference_frequencies.empty();
      summary["verification"] = !verification_failure.empty() ? "failed" : asked ? "passed" : "none";
    }
    folder->write_summary(summary);
    folder.reset();
    if (!verification_failure.empty())
      throw ComputationError(verification_failure);
  }

  void
  Simulator::check_verification(const std::vector<CycleRecord> &records) const
  {
    if (records.empty())
      return;
    const VerificationParameters &v = parameters.verification;
    std::ostringstream            failures;
    const CycleRecord &           last = records.back();
    if (v.max_l2_error > 0 && !(last.l2 <= v.max_l2_error))
      failures << "\n  relative L2 error " << num(last.l2, 4) << " exceeds the limit "
               << v.max_l2_error;
    if (v.max_energy_error > 0 && !(last.energy <= v.max_energy_error))
      failures << "\n  relative energy error " << num(last.energy, 4)
               << " exceeds the limit " << v.max_energy_error;
    if (v.max_stress_error > 0 && !(last.stress <= v.max_stress_error))
      failures << "\n  relative stress L2 error " << num(last.stress, 4)
               << " exceeds the limit " << v.max_stress_error;
    if (records.size() >= 2)
      {
        const auto & a  = records[records.size() - 2];
        const double lh = std::log(a.h / last.h);
        const double r2 = std::log(a.l2 / last.l2) / lh;
        const double re = std::log(a.energy / last.energy) / lh;
        if (v.expected_l2_rate > 0 && !(std::abs(r2 - v.expected_l2_rate) <= v.rate_tolerance))
          failures << "\n  L2 rate " << num(r2, 3) << " is not within " << v.rate_tolerance
                   << " of the expected " << v.expected_l2_rate;
        if (v.expected_energy_rate > 0 &&
            !(std::abs(re - v.expected_energy_rate) <= v.rate_tolerance))
          failures << "\n  energy rate " << num(re, 3) << " is not within "
                   << v.rate_tolerance << " of the expected " << v.expected_energy_rate;
      }
    for (unsigned int i = 0; i < v.probe_references.size(); ++i)
      {
        const Tensor<1, 3> &ref = v.probe_references[i];
        if (!last.probe_found[i])
          {
            failures << "\n  probe " << i << " lies outside every body";
            continue;
          }
        const double dev = (last.probes[i] - ref).norm() / ref.norm();
        pcout << "Probe " << i << " vs reference " << vec(ref, ref.norm()) << ": relative deviation "
              << (default_digits() < 7 && dev <= v.probe_tolerance ?
                    "within " + num(v.probe_tolerance) :
                    num_or_below(dev, 1e-8, 3))
              << '\n';
        if (!(dev <= v.probe_tolerance))
          failures << "\n  probe " << i << " displacement " << vec(last.probes[i])
                   << " deviates from the reference " << vec(ref) << " by " << num(dev, 3)
                   << " (relative), more than " << v.probe_tolerance;
      }
    if (!failures.str().empty())
      throw ComputationError("verification failed (subsection Verification):" + failures.str());
    if (v.max_l2_error > 0 || v.max_energy_error > 0 || v.max_stress_error > 0 ||
        v.expected_l2_rate > 0 ||
        v.expected_energy_rate > 0 || !v.probe_references.empty())
      pcout << "Verification: passed\n";
  }
} // namespace meshtie
