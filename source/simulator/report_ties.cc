#include <deal.II/base/mpi.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/output/postprocess.h>
#include <meshtie/output/tie_diagnostics.h>
#include <meshtie/output/tie_report.h>
#include <meshtie/system/rigid_modes.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "cycle.h"

// What the ties are and how well they held: the tie report of a cycle
// (output/tie_report.cc: pairs, counts, untied slave nodes, mortar warnings;
// here the DoF counts) and the static run's tie diagnostics (jumps across the
// joint, interface force and traction against the stresses of both sides).
namespace meshtie
{
  void
  Simulator::report_ties(Cycle &cy)
  {
    const ElasticSystem &system = *cy.system;
    const Ties          &ties   = *cy.ties;
    Json                &c      = cy.json;
    const TieReport      report = report_tie_pairs(
      pcout, system, ties, parameters.contact, parameters.statics);
    if (report.has_mortar_integration)
      c["mortar_integration"] = report.mortar_integration;

    const unsigned long long n_dofs = system.dof_map.n_dofs();
    pcout << "Total DoFs: " << n_dofs
          << ", constrained: " << system.n_dirichlet_constraints
          << " Dirichlet, " << system.n_tie_constraints << " tie\n";
    c["dofs"] = n_dofs;
    c["constrained_dofs_dirichlet"] =
      static_cast<unsigned long long>(system.n_dirichlet_constraints);
    c["constrained_dofs_tie"] =
      static_cast<unsigned long long>(system.n_tie_constraints);
    c["ties"]      = report.pairs;
    cy.tie_results = Json::array();
    for (unsigned int i = 0; i < ties.pairs.size(); ++i)
      {
        Json j           = Json::object();
        j["slave_body"]  = cy.bodies[ties.pairs[i].slave]->parameters.name;
        j["master_body"] = cy.bodies[ties.pairs[i].master]->parameters.name;
        cy.tie_results.push_back(j);
      }
  }

  namespace
  {
    /** Per pair: the displacement jumps at and between the slave nodes and
     * the traction jump (relative figures below their floors printed as
     * bounds), into the pairs' tie results. */
    void
    report_tie_jumps(ConditionalOStream          &pcout,
                     const ElasticSystem         &system,
                     const Ties                  &ties,
                     const std::vector<TieJumps> &jumps,
                     const double                 umax,
                     const double                 stress_scale,
                     const std::vector<double>   &stress_floor,
                     Json                        &tie_results)
    {
      const auto &bodies = system.bodies;
      for (unsigned int i = 0; i < jumps.size(); ++i)
        {
          const auto &j  = jumps[i];
          const auto &tp = ties.pairs[i];
          pcout << "Tie " << bodies[tp.slave]->parameters.name << ":"
                << bodies[tp.master]->parameters.name
                << " jumps / max |u|: at slave nodes "
                << num_or_below(j.max_node_jump / umax, 1e-10, 2)
                << " (without the offset rotation "
                << num_or_below(j.max_node_jump_plain / umax, 1e-10, 2)
                << "), between nodes "
                << num_or_below(j.max_between_jump / umax, 1e-10, 2) << '\n';
          if (j.max_traction <= 1e-8 * stress_scale)
            pcout
              << "Tie " << bodies[tp.slave]->parameters.name << ":"
              << bodies[tp.master]->parameters.name
              << " traction jump: not measured (slave tractions at round-off level)\n";
          else if (j.max_traction > 0)
            pcout << "Tie " << bodies[tp.slave]->parameters.name << ":"
                  << bodies[tp.master]->parameters.name
                  << " traction jump / max slave traction: max "
                  << num_or_below(j.max_traction_jump / j.max_traction,
                                  stress_floor[i],
                                  3)
                  << ", rms "
                  << num_or_below(j.rms_traction_jump / j.max_traction,
                                  stress_floor[i],
                                  3)
                  << " (" << j.n_points << " points)\n";
          Json &jt                      = tie_results[i];
          jt["max_node_jump"]           = j.max_node_jump;
          jt["max_node_jump_no_offset"] = j.max_node_jump_plain;
          jt["max_jump_between_nodes"]  = j.max_between_jump;
          jt["max_traction_jump"]       = j.max_traction_jump;
          jt["rms_traction_jump"]       = j.rms_traction_jump;
          jt["max_slave_traction"]      = j.max_traction;
          jt["traction_points"]         = j.n_points;
        }
    }

    /** Per pair: the interface force, the traction's range and its misfits
     * to the stresses of both sides (@p traction_measured: above round-off),
     * into the pairs' tie results. */
    void
    report_interface_traction(ConditionalOStream        &pcout,
                              const ElasticSystem       &system,
                              const Ties                &ties,
                              const InterfaceTraction   &traction,
                              const StaticResults       &res,
                              const double               stress_scale,
                              const double               force_accuracy,
                              const std::vector<double> &stress_floor,
                              std::vector<bool>         &traction_measured,
                              Json                      &tie_results)
    {
      const auto &bodies = system.bodies;
      for (unsigned int i = 0; i < traction.pairs.size(); ++i)
        {
          const auto       &p    = traction.pairs[i];
          const auto       &tp   = ties.pairs[i];
          const std::string name = bodies[tp.slave]->parameters.name + ":" +
                                   bodies[tp.master]->parameters.name;
          if (p.n_nodes == 0)
            continue;
          Json &jt = tie_results[i];
          // the loads, or the force of the scene's strain scale over its
          // extent squared (a rigid motion prescribed, no loads: every
          // force is round-off)
          const double extent = 2 * assembly_extent(system).second;
          const double force_scale =
            std::max({res.force_scale,
                      stress_scale * extent * extent,
                      1e-300,
                      force_accuracy * res.force_scale / 1e-10});
          pcout << "Tie " << name << " interface force on the slave = "
                << vec(p.force, force_scale) << '\n';
          jt["interface_force"] = json_vec(p.force);
          traction_measured[i]  = !(p.max_lambda <= 1e-8 * stress_scale);
          if (p.max_lambda <= 1e-8 * stress_scale)
            {
              pcout
                << "Tie " << name
                << " interface traction: not measured (at round-off level)\n";
              continue;
            }
          const double t = p.max_lambda;
          pcout << "Tie " << name << " interface traction ("
                << (tp.mortar ? "mortar multiplier D^-1 r" :
                                "nodal force / tributary area")
                << ", " << p.n_nodes << " slave nodes): normal "
                << num(std::abs(p.min_normal) < 1e-10 * t ? 0. : p.min_normal,
                       4)
                << " .. "
                << num(std::abs(p.max_normal) < 1e-10 * t ? 0. : p.max_normal,
                       4)
                << ", max shear " << num_or_below(p.max_shear, 1e-10 * t, 4)
                << '\n';
          pcout
            << "Tie " << name
            << " interface traction vs sigma n / max |traction|: slave side max "
            << num_or_below(p.max_slave_misfit / t, stress_floor[i], 3)
            << ", rms "
            << num_or_below(p.rms_slave_misfit / t, stress_floor[i], 3)
            << "; master side max "
            << num_or_below(p.max_master_misfit / t, stress_floor[i], 3)
            << ", rms "
            << num_or_below(p.rms_master_misfit / t, stress_floor[i], 3)
            << '\n';
          jt["interface_traction_nodes"]               = p.n_nodes;
          jt["interface_traction_max"]                 = p.max_lambda;
          jt["interface_normal_traction_min"]          = p.min_normal;
          jt["interface_normal_traction_max"]          = p.max_normal;
          jt["interface_shear_traction_max"]           = p.max_shear;
          jt["interface_traction_vs_slave_stress_max"] = p.max_slave_misfit / t;
          jt["interface_traction_vs_slave_stress_rms"] = p.rms_slave_misfit / t;
          jt["interface_traction_vs_master_stress_max"] =
            p.max_master_misfit / t;
          jt["interface_traction_vs_master_stress_rms"] =
            p.rms_master_misfit / t;
        }
    }
  } // namespace

  InterfaceTraction
  Simulator::tie_results(
    Cycle                                                         &cy,
    const TrilinosWrappers::MPI::Vector                           &solution,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const StaticResults                                           &res)
  {
    const auto          &bodies = cy.bodies;
    const ElasticSystem &system = *cy.system;
    const Ties          &ties   = *cy.ties;
    Json                &c      = cy.json;
    Json                &phases = cy.phases;
    Timer               &timer  = cy.timer;
    InterfaceTraction    traction;
    // ---- how well the ties hold
    if (!ties.pairs.empty())
      {
        // tractions at round-off level (a strain-free state) are noise
        double e_max = 0;
        for (const auto &body : bodies)
          e_max = std::max(e_max, body->material.youngs_modulus);
        const double stress_scale =
          e_max * res.max_displacement / (2 * assembly_extent(system).second);
        TimerOutput::Scope            scope(timer_output, "Tie diagnostics");
        TrilinosWrappers::MPI::Vector ghosted(system.dof_map.locally_owned,
                                              tie_evaluation_dofs(system, ties),
                                              comm);
        ghosted          = solution;
        const auto jumps = evaluate_tie_jumps(
          system, ties, ghosted, u, parameters.contact.rigid_correction);
        const double umax = std::max(res.max_displacement, 1e-300);
        // below this, a relative stress difference is round-off: stresses
        // from displacements carry lambda / (2 mu) times their relative error
        // (5000 at nu = 0.4999), so the floor grows with it
        // (and after CG with its accuracy: a CG to a relative residual of
        // 1e-10 leaves up to 6e-8 of the tractions, measured on the mortar
        // patch test, where a factorization leaves 1e-14)
        const double solve_noise =
          cy.iterative_solve ? 1000 * cy.solve_accuracy : 1e-10;
        const auto stress_floor = [&](const TiePairStatistics &tp) {
          double ratio = 1;
          for (const unsigned int b : {tp.slave, tp.master})
            ratio = std::max(ratio,
                             bodies[b]->material.lambda() /
                               (2 * bodies[b]->material.mu()));
          return std::pow(10.,
                          std::ceil(std::log10(solve_noise * ratio) - 1e-9));
        };
        cy.tie_traction_measured.assign(jumps.size(), false);
        cy.tie_stress_floor.assign(jumps.size(), 0.);
        for (unsigned int i = 0; i < jumps.size(); ++i)
          cy.tie_stress_floor[i] = stress_floor(ties.pairs[i]);
        report_tie_jumps(pcout,
                         system,
                         ties,
                         jumps,
                         umax,
                         stress_scale,
                         cy.tie_stress_floor,
                         cy.tie_results);
        // the interface traction: the slave residual per unit of tied area
        traction =
          evaluate_interface_traction(system, ties, ghosted, u, res.tie_forces);
        report_interface_traction(pcout,
                                  system,
                                  ties,
                                  traction,
                                  res,
                                  stress_scale,
                                  cy.force_accuracy,
                                  cy.tie_stress_floor,
                                  cy.tie_traction_measured,
                                  cy.tie_results);
      }
    end_phase(phases, "Tie diagnostics", timer);
    c["tie_results"] = cy.tie_results;
    return traction;
  }

  namespace
  {
    /**
     * The estimated error (squared) and the volume of the cells at the joint
     * of pair @p i on this rank: the slave cells of its tied nodes and the
     * master cells of the DoFs its lines name (@p pair_of_row: the pair of
     * each tied DoF; @p ghosts: the DoFs the marks are read at).
     */
    std::pair<double, double>
    joint_error_and_volume(
      const ElasticSystem                                   &system,
      const Ties                                            &ties,
      const std::vector<Vector<float>>                      &ind,
      const unsigned int                                     i,
      const std::map<types::global_dof_index, unsigned int> &pair_of_row,
      const IndexSet                                        &ghosts)
    {
      const MPI_Comm                             comm   = system.comm;
      const auto                                &bodies = system.bodies;
      const auto                                &tp     = ties.pairs[i];
      LinearAlgebra::distributed::Vector<double> mark(
        system.dof_map.locally_owned, ghosts, comm);
      for (const auto &l : ties.lines)
        {
          const auto it = pair_of_row.find(l.row);
          if (it == pair_of_row.end() || it->second != i)
            continue;
          mark(l.row) += 1;
          for (const auto &e : l.entries)
            if (ghosts.is_element(e.first))
              mark(e.first) += 1;
        }
      mark.compress(VectorOperation::add);
      mark.update_ghost_values();
      double e2 = 0, v = 0;
      for (const unsigned int b : {tp.slave, tp.master})
        {
          const Body                          &body = *bodies[b];
          std::vector<types::global_dof_index> indices(
            body.fe.n_dofs_per_cell());
          for (const auto &cell : body.dof_handler.active_cell_iterators())
            if (cell->is_locally_owned())
              {
                cell->get_dof_indices(indices);
                bool at_joint = false;
                for (const auto k : indices)
                  {
                    const auto g = system.dof_map.to_global(b, k);
                    at_joint =
                      at_joint || (ghosts.is_element(g) && mark(g) > 0);
                    if (at_joint)
                      break;
                  }
                if (!at_joint)
                  continue;
                const double e = ind[b][cell->active_cell_index()];
                e2 += e * e;
                v += cell->measure();
              }
        }
      return {e2, v};
    }

    /** 100 x: whole numbers from 10 %, two digits below. */
    std::string
    percent_text(const double x)
    {
      return 100 * x >= 9.5 ?
               std::to_string(static_cast<long>(std::lround(100 * x))) :
               num(100 * x, 2);
    }

    /** The estimated error (squared) and the volume of all bodies (collective).
     */
    std::pair<double, double>
    scene_error_and_volume(const std::vector<std::unique_ptr<Body>> &bodies,
                           const std::vector<Vector<float>>         &ind,
                           const MPI_Comm                            comm)
    {
      double e2 = 0, v = 0;
      for (unsigned int b = 0; b < bodies.size(); ++b)
        for (const auto &cell : bodies[b]->dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              const double e = ind[b][cell->active_cell_index()];
              e2 += e * e;
              v += cell->measure();
            }
      return {Utilities::MPI::sum(e2, comm), Utilities::MPI::sum(v, comm)};
    }

    /** What the joint's share of the estimated error says (the verdict's
     * first sentence). */
    std::string
    joint_sentence(const bool   noise,
                   const bool   concentrated,
                   const double share,
                   const double volume,
                   const double density,
                   const bool   mortar)
    {
      if (noise)
        return "the estimated error is at the solve's noise, the joint does "
               "not limit the accuracy";
      std::string s = "the cells at the joint hold " + percent_text(share) +
                      " % of the estimated error (squared) in " +
                      percent_text(volume) + " % of the volume (" +
                      num(density, 2) + " x the average density): ";
      if (concentrated)
        return s +
               "the error concentrates at the joint; refine its cells ('Local "
               "refinement' toward the tied surfaces) or raise the order of its "
               "sides" +
               (mortar ? "" :
                         ", or tie with 'Tie method = mortar' (node-to-face "
                         "ties do not pass the patch test on non-matching "
                         "meshes)");
      return s + "the joint does not limit the accuracy (within a factor 3 of "
                 "its volume's share)";
    }

    /**
     * Where the largest traction misfit of tie pair @p p is (the verdict's
     * second sentence): only where it is no round-off (@p measured, above
     * @p floor of the largest traction) and stands out of the rms (a uniform
     * misfit, or one of round-off, has no place: its largest node is any of
     * many).
     */
    std::string
    misfit_sentence(const InterfaceTraction::Pair &p,
                    const double                   floor,
                    const bool                     measured,
                    const double                   extent)
    {
      const double t  = std::max(p.max_lambda, 1e-300);
      const double mm = p.max_master_misfit / t, rms = p.rms_master_misfit / t;
      if (!measured || mm < floor)
        return ". The traction misfit is at round-off level.\n";
      if (mm < 1.5 * rms)
        return ". The traction misfit (master side) is about uniform over the "
               "joint (max " +
               num(mm / rms, 2) +
               " x its rms): a difference of the two sides' stresses, not a "
               "place.\n";
      std::ostringstream o;
      o << ". The largest traction misfit (master side) is at "
        << vec(p.max_master_misfit_at, extent)
        << (p.max_master_misfit_on_rim ?
              ", on the rim of the joint, where the stresses are singular or "
              "least resolved: the rms misfit is the figure of the tie" :
              ", inside the joint")
        << ".\n";
      return o.str();
    }
  } // namespace

  void
  Simulator::tie_verdicts(Cycle &cy, const InterfaceTraction &traction)
  {
    const auto &bodies = cy.bodies;
    const auto &ind    = cy.error_indicator;
    if (!cy.ties || cy.ties->pairs.empty() || !cy.estimate.available ||
        ind.size() != bodies.size())
      return;
    const ElasticSystem &system = *cy.system;
    const Ties          &ties   = *cy.ties;
    // the estimated error (squared) and the volume of the whole scene
    const auto [e2_total, v_total] = scene_error_and_volume(bodies, ind, comm);
    if (!(e2_total > 0) || !(v_total > 0))
      return;
    std::map<types::global_dof_index, unsigned int> pair_of_row;
    for (const auto &node : ties.nodes)
      if (node.tied)
        for (const auto d : node.dofs)
          pair_of_row[d] = ties.pair_index(node.body, node.master);
    const IndexSet ghosts = tie_evaluation_dofs(system, ties);
    const double   extent = 2 * assembly_extent(system).second;
    Json          &jc     = cy.json;
    for (unsigned int i = 0; i < ties.pairs.size(); ++i)
      {
        const auto &tp = ties.pairs[i];
        if (i >= traction.pairs.size() || traction.pairs[i].n_nodes == 0)
          continue;
        const auto [e2_mine, v_mine] =
          joint_error_and_volume(system, ties, ind, i, pair_of_row, ghosts);
        double e2 = e2_mine, v = v_mine;
        e2                      = Utilities::MPI::sum(e2, comm);
        v                       = Utilities::MPI::sum(v, comm);
        const double      share = e2 / e2_total, volume = v / v_total;
        const double      density = volume > 0 ? share / volume : 0.;
        const std::string name    = bodies[tp.slave]->parameters.name + ":" +
                                 bodies[tp.master]->parameters.name;
        const auto &p = traction.pairs[i];
        // (the joint's cells of a coarse scene are much of its volume: the
        // density cannot exceed 1 / volume share, so a majority share
        // counts too)
        // (an estimate at the solve's noise has no distribution: a patch test)
        const bool noise = cy.estimate.energy < cy.estimate.energy_floor;
        const bool concentrated =
          !noise && (density > 3 || (share > 0.5 && density > 1.5));
        pcout << "Tie " << name << " verdict: "
              << joint_sentence(
                   noise, concentrated, share, volume, density, tp.mortar);
        const double floor =
          i < cy.tie_stress_floor.size() ? cy.tie_stress_floor[i] : 1e-10;
        // (with the estimate at the solve's noise, or tractions at round-off,
        // the misfit is round-off too: its place differs between processors)
        const bool measured = i < cy.tie_traction_measured.size() &&
                              cy.tie_traction_measured[i] && !noise;
        pcout << misfit_sentence(p, floor, measured, extent);
        Json &jt      = cy.tie_results[i];
        jt["verdict"] = noise ? "the estimated error is at the solve's noise" :
                        concentrated ? "the error concentrates at the joint" :
                                       "the joint does not limit the accuracy";
        jt["joint_error_share"]        = share;
        jt["joint_volume_share"]       = volume;
        jt["joint_error_density"]      = density;
        jt["max_slave_misfit_at"]      = json_vec(p.max_slave_misfit_at);
        jt["max_slave_misfit_on_rim"]  = p.max_slave_misfit_on_rim;
        jt["max_master_misfit_at"]     = json_vec(p.max_master_misfit_at);
        jt["max_master_misfit_on_rim"] = p.max_master_misfit_on_rim;
      }
    jc["tie_results"] = cy.tie_results;
  }
} // namespace meshtie
