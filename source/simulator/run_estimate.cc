#include <deal.II/base/timer.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/exit_status.h>
#include <meshtie/base/format.h>
#include <meshtie/output/error_estimate.h>
#include <meshtie/output/exact_solution.h>
#include <meshtie/output/postprocess.h>
#include <meshtie/solvers/degree_transfer.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/rigid_modes.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include "cycle.h"

// The static analysis' estimate of its own discretisation error: the scene
// again with every order raised by one (p-hierarchical), the differences in
// the energy norm and in the quantities the run reports, and, where an exact
// answer is known, how honest the estimate is (its effectivity).
namespace meshtie
{
  namespace
  {
    /** Quantities whose estimate and true error are compared (effectivity). */
    struct Effectivity
    {
      std::string name;
      double      estimate, error;
    };
  } // namespace

  std::string
  Simulator::quietly(const std::function<void()> &work)
  {
    const bool         talk   = pcout.is_active();
    const double       volume = volume_deviation;
    const unsigned int digits = default_digits();
    std::string        failure;
    pcout.set_condition(false);
    try
      {
        work();
      }
    catch (const std::exception &e)
      {
        failure = e.what();
      }
    pcout.set_condition(talk);
    volume_deviation = volume;
    default_digits() = digits;
    return failure;
  }

  void
  Simulator::build_enriched(const Cycle &cy, Cycle &fine)
  {
    fine.degree_increment   = cy.degree_increment + 1;
    fine.global_refinements = cy.global_refinements;
    fine.degree_increase    = cy.degree_increase;
    fine.adaptive           = cy.adaptive;
    fine.grading            = cy.grading;
    build_bodies(fine);
    build_system(fine);
    build_ties(fine);
    check_supports(fine);
    assemble_system(fine);
  }

  namespace
  {
    /**
     * With the automatic tolerance, the estimates that an energy target
     * resolves: from 20 x the target, rounded down to a power of ten (at
     * least 1e-8). Below it an estimate is the solves' noise.
     */
    double
    automatic_estimate_floor(const double target)
    {
      return std::max(1e-8,
                      std::pow(10.,
                               std::floor(std::log10(20 * target) + 1e-9)));
    }

    /** x rounded up to a power of ten. */
    double
    power_of_ten(const double x)
    {
      return std::pow(10., std::ceil(std::log10(x) - 1e-9));
    }
  } // namespace

  bool
  Simulator::automatic_algebraic_error(const Cycle &cy) const
  {
    if (!parameters.solver.automatic_tolerance ||
        parameters.solver.type == SolverParameters::Type::direct ||
        cy.system->pressure ||
        parameters.error_estimate.method ==
          ErrorEstimateParameters::Method::none)
      return false;
    for (const auto &body : cy.bodies)
      if (body->parameters.fe_degree >= 8)
        return false;
    return true;
  }

  double
  Simulator::needed_algebraic_error(
    Cycle                               &cy,
    const TrilinosWrappers::MPI::Vector &solution,
    const double                         target)
  {
    // the estimates as estimate_static_error() computes them (the same
    // scales and floors), without a word
    const ElasticSystem &system = *cy.system;
    const ElasticSystem &fine   = *cy.enriched->cycle->system;
    const unsigned int   n      = cy.bodies.size();
    std::vector<LinearAlgebra::distributed::Vector<double>> u(n), u_fine(n);
    for (unsigned int b = 0; b < n; ++b)
      {
        system.extract_body_vector(solution, b, u[b]);
        fine.extract_body_vector(cy.enriched->solution, b, u_fine[b]);
      }
    const auto evaluate =
      [&](const ElasticSystem                                           &s,
          const std::vector<LinearAlgebra::distributed::Vector<double>> &v,
          const Ties                                                    &ties) {
        return evaluate_static(s,
                               v,
                               ties.lines,
                               parameters.verification,
                               parameters.verification_frame(),
                               parameters.output.probe_points);
      };
    Cycle::Enriched &e             = *cy.enriched;
    e.res                          = evaluate(system, u, *cy.ties);
    e.fres                         = evaluate(fine, u_fine, *e.cycle->ties);
    e.difference                   = energy_difference(system, u, fine, u_fine);
    e.u_fine                       = u_fine;
    e.evaluated                    = true;
    const StaticResults    &res    = e.res;
    const StaticResults    &fres   = e.fres;
    const EnergyDifference &d      = e.difference;
    const double            length = 2 * assembly_extent(system).second;
    const double strain_unit = length > 0 ? d.displacement_norm / length : 0.;
    const double energy_ref =
      relative_error_reference(d.energy_norm, strain_unit, 1e-6);
    const double u_max = std::max(res.max_displacement, fres.max_displacement);
    double       e_max = 0;
    for (const auto &body : cy.bodies)
      e_max = std::max(e_max, body->material.youngs_modulus);
    const double stiff_force = e_max * u_max * length;

    // a quantity whose estimate is at least the floor (20 x the target,
    // rounded down to a power of ten) is resolved and asks for 1/20 of its
    // estimate; below it is the solves' noise (a reaction fixed by
    // equilibrium, a patch test), printed as a bound. An energy estimate
    // below it: the mesh gives more than the solves did
    const double resolved = automatic_estimate_floor(target);
    const double energy   = energy_ref > 0 ? d.energy / energy_ref : 0.;
    double       needed   = energy >= resolved ? energy / 20 : target / 100;
    cy.algebraic_target_reason =
      energy >= resolved ?
        "energy " + num(energy, 2) :
        "the energy estimate below 20 x the target: the mesh resolves more";
    for (unsigned int i = 0; i < res.probes.size(); ++i)
      if (res.probes[i].found && fres.probes[i].found)
        {
          const double ref =
            std::max(fres.probes[i].displacement.norm(), 1e-3 * u_max);
          const double r =
            ref > 0 ? (fres.probes[i].displacement - res.probes[i].displacement)
                          .norm() /
                        ref :
                      0.;
          if (r >= resolved && r / 20 < needed)
            {
              needed = r / 20;
              cy.algebraic_target_reason =
                "probe " + vec(res.probes[i].point) + " " + num(r, 2);
            }
        }
    for (unsigned int i = 0;
         i < res.reactions.size() && i < fres.reactions.size();
         ++i)
      {
        const ReactionForce &r = res.reactions[i], &f = fres.reactions[i];
        const double         scale = std::max(
          {f.force.norm(), 1e-2 * fres.force_scale, 1e-6 * stiff_force});
        const double rel = scale > 0 ? (f.force - r.force).norm() / scale : 0.;
        // (a reaction's noise is up to 50 x the energy target, measured:
        // resolved from 100 x it, as estimate_static_error() prints it)
        if (rel >= std::max(resolved, power_of_ten(100 * target)) &&
            rel / 20 < needed)
          {
            needed                     = rel / 20;
            cy.algebraic_target_reason = "reaction " +
                                         cy.bodies[r.body]->parameters.name +
                                         '/' + r.condition + " " + num(rel, 2);
          }
      }
    return needed;
  }

  void
  Simulator::solve_to_estimate(Cycle                         &cy,
                               TrilinosWrappers::MPI::Vector &solution,
                               SolveStatistics               &stats)
  {
    // First, and at most, 1e-9 of the solution's energy norm: every estimate
    // from 1e-8 up is resolved without a second solve, and every figure the
    // run prints with 7 digits stays the same on any number of ranks and any
    // processor (measured at 5e-8 on the tied cubes: stress components at a
    // probe differ by 3e-6 between 1 and 3 ranks, a clamp reaction of a
    // slender beam by 4e-8; at 1e-9 by less than 1e-7)
    SolverParameters prm = parameters.solver;
    prm.energy_target    = 1e-9;
    TrilinosWrappers::MPI::Vector condensed;
    stats              = solve_static(*cy.system, prm, solution, &condensed);
    cy.enriched        = std::make_unique<Cycle::Enriched>();
    Cycle::Enriched &e = *cy.enriched;
    Timer            wall(comm, true);
    e.cycle   = std::make_unique<Cycle>(cy.index, comm);
    e.failure = quietly([&] {
      build_enriched(cy, *e.cycle);
      e.stats = solve_static(*e.cycle->system, prm, e.solution, &e.condensed);
    });
    e.time    = wall.wall_time();
    // solved further, warm, while the estimate asks for more than a solve
    // met (at most 4 times; a solve that stopped on its residual went as far
    // as CG goes: 'Tolerance' 1e-10 or the round-off floor)
    for (unsigned int round = 0; round < 4 && e.failure.empty(); ++round)
      {
        const double needed =
          needed_algebraic_error(cy, solution, prm.energy_target);
        if (!(needed < prm.energy_target) ||
            (!stats.met_energy_target && !e.stats.met_energy_target))
          break;
        prm.energy_target = needed;
        e.evaluated       = false;
        if (stats.met_energy_target)
          {
            const SolveStatistics first = stats;
            stats = solve_static(*cy.system, prm, solution, &condensed);
            stats.iterations += first.iterations;
            stats.refinement_steps += first.refinement_steps + 1;
            stats.setup_time += first.setup_time;
            stats.solve_time += first.solve_time;
          }
        if (e.stats.met_energy_target)
          {
            wall.restart();
            const SolveStatistics first = e.stats;
            e.failure                   = quietly([&] {
              e.stats =
                solve_static(*e.cycle->system, prm, e.solution, &e.condensed);
            });
            e.stats.iterations += first.iterations;
            e.time += wall.wall_time();
          }
      }
    cy.energy_stopped = stats.met_energy_target;
    cy.solve_accuracy =
      stats.met_energy_target ? std::max(prm.energy_target, 1e-10) : 1e-10;
    e.accuracy =
      e.stats.met_energy_target ? std::max(prm.energy_target, 1e-10) : 1e-10;
    cy.algebraic_error = stats.algebraic_error;
  }

  std::string
  Simulator::solve_enriched_two_level(
    Cycle                                                         &cy,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u)
  {
    // The scene at p + 1 matrix-free, CG preconditioned by two levels:
    // Chebyshev smoothing at p + 1, the direct solve's factorization of the
    // scene at p as the coarse solve, from the interpolated solution (below:
    // to 1e-3 of the residual tolerance). The estimate is the same as with a
    // factorization at p + 1, for a fraction of its time and memory
    // (measured on one core: the clamped cube of 4^3 cells at p = 6, 73167
    // DoFs at p + 1, 5 iterations, the estimate 3.8 s against 38.5 s, the run
    // 12.8 against 48.4 s, peak memory 3.6 against 8.3 GB; the CubeSat at
    // p = 2, 97704 DoFs at p + 1, 106 iterations (thin walls), the run 8.7
    // against 20.8 s, 0.8 against 3.2 GB; the same estimates to their
    // printed digits)
    cy.enriched                = std::make_unique<Cycle::Enriched>();
    Cycle::Enriched &e         = *cy.enriched;
    e.cycle                    = std::make_unique<Cycle>(cy.index, comm);
    e.cycle->force_matrix_free = true;
    CoarseLevel level;
    return quietly([&] {
      build_enriched(cy, *e.cycle);
      const ElasticSystem &fine = *e.cycle->system;
      build_degree_transfer(*cy.system, fine, level);
      level.solve =
        [f = cy.factorization](TrilinosWrappers::MPI::Vector       &x,
                               const TrilinosWrappers::MPI::Vector &b) {
          f->solve(x, b);
        };
      level.description =
        "the factorization of the scene at p as the coarse solve";
      interpolate_degree(*cy.system, u, fine, e.condensed);
      // as accurate as a factorization: a relative residual 1e-3 of
      // 'Tolerance' (at 'Tolerance' 1e-10 the rigidly rotated wedges, whose
      // estimate is all noise, showed 2e-8 in energy and 6e-7 in a reaction;
      // at 1e-13 what the factorization at p + 1 shows, below 1e-8), or
      // the round-off floor of f - K u; a few more iterations of a fast
      // preconditioner
      SolverParameters prm = parameters.solver;
      prm.type             = SolverParameters::Type::matrix_free;
      prm.energy_target    = 0;
      prm.tolerance        = 1e-3 * parameters.solver.tolerance;
      e.stats = solve_static(fine, prm, e.solution, &e.condensed, &level);
    });
  }

  std::vector<Vector<float>>
  Simulator::estimate_static_error(
    Cycle                                                         &cy,
    const StaticResults                                           &res,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u)
  {
    using Method = ErrorEstimateParameters::Method;
    if (parameters.error_estimate.method == Method::none)
      return {};
    const auto          &bodies = cy.bodies;
    const ElasticSystem &system = *cy.system;
    Json                 je;
    je["method"] = "p-hierarchical";
    for (const auto &body : bodies)
      if (body->parameters.fe_degree >= 8)
        {
          // (an explicit 'p-hierarchical' with p = 8 is refused when the file
          // is read)
          pcout
            << "Error estimate: none (body " << body->parameters.name
            << " has p = 8, the highest order; the p-hierarchical estimate needs p + 1)\n";
          je["method"]              = "none";
          je["reason"]              = "a body has p = 8, the highest order";
          cy.json["error_estimate"] = je;
          return {};
        }

    // ---- the scene at p + 1, quietly (built and solved already by
    // solve_to_estimate() with the automatic tolerance)
    Timer                            wall(comm, true);
    std::unique_ptr<Cycle::Enriched> enriched = std::move(cy.enriched);
    std::vector<LinearAlgebra::distributed::Vector<double>> u_fine(
      bodies.size());
    StaticResults fres;
    double        fine_residual = 0;
    double        fine_accuracy = parameters.solver.tolerance;
    double        earlier_time  = 0;
    std::string   failure;
    if (enriched)
      {
        failure      = enriched->failure;
        earlier_time = enriched->time;
      }
    else
      {
        if (cy.factorization)
          {
            failure  = solve_enriched_two_level(cy, u);
            enriched = std::move(cy.enriched);
          }
        else
          enriched = std::make_unique<Cycle::Enriched>();
        if (!cy.factorization || !failure.empty())
          {
            // assembled and solved as the scene was (or where the two
            // levels failed: their failure goes into summary.json)
            if (!failure.empty())
              je["two_level_failure"] = failure;
            cy.factorization.reset();
            enriched->cycle = std::make_unique<Cycle>(cy.index, comm);
            failure         = quietly([&] {
              build_enriched(cy, *enriched->cycle);
              enriched->stats = solve_static(*enriched->cycle->system,
                                             parameters.solver,
                                             enriched->solution);
            });
          }
        cy.factorization.reset();
        enriched->accuracy = parameters.solver.tolerance;
      }
    je["enriched_solve"] = enriched->stats.method;
    if (enriched->stats.iterative)
      je["enriched_iterations"] = enriched->stats.iterations;
    Cycle &fine   = *enriched->cycle;
    fine_residual = enriched->stats.relative_residual;
    fine_accuracy = enriched->accuracy;
    if (failure.empty() && enriched->evaluated)
      {
        // (evaluated by the automatic tolerance for the final solutions)
        u_fine = enriched->u_fine;
        fres   = enriched->fres;
      }
    else if (failure.empty())
      failure = quietly([&] {
        for (unsigned int b = 0; b < bodies.size(); ++b)
          fine.system->extract_body_vector(enriched->solution, b, u_fine[b]);
        fres = evaluate_static(*fine.system,
                               u_fine,
                               fine.ties->lines,
                               parameters.verification,
                               parameters.verification_frame(),
                               parameters.output.probe_points);
      });
    if (!failure.empty())
      {
        if (parameters.error_estimate.method == Method::p_hierarchical)
          throw ComputationError(
            "the p-hierarchical error estimate ('Method = p-hierarchical' "
            "in subsection Error estimate) could not solve the scene at "
            "p + 1: " +
            failure);
        pcout
          << "Warning: no error estimate: the scene at p + 1 (the p-hierarchical estimate) "
             "failed: "
          << failure << '\n';
        je["method"]              = "none";
        je["reason"]              = failure;
        cy.json["error_estimate"] = je;
        return {};
      }
    const EnergyDifference d =
      enriched->evaluated ? enriched->difference :
                            energy_difference(system, u, *fine.system, u_fine);
    wall.stop();
    const double             estimate_time = earlier_time + wall.wall_time();
    const unsigned long long fine_dofs     = fine.system->dof_map.n_dofs();

    // ---- what it says. Relative figures below 100 x the accuracy of the two
    // solves (their tolerance, or the relative residual they reached where
    // f - K u hits its round-off floor: thin parts, stiffness contrasts),
    // at least 1e-8, are their noise: printed as a bound, rounded up to a
    // power of ten. At the round-off floor the residual, and so the bound,
    // changes with the machine: in test mode it prints without its digits
    // (with the automatic tolerance, CG stopped on an energy target: the
    // estimates above 20 x it were resolved, the floor is the power of ten
    // below that)
    const double tolerance = parameters.solver.tolerance;
    const bool   energy_stopped =
      cy.energy_stopped || enriched->stats.met_energy_target;
    const double accuracy =
      energy_stopped ?
        std::max({cy.solve_accuracy,
                  fine_accuracy,
                  cy.energy_stopped ? 0. : cy.force_accuracy / 10,
                  enriched->stats.met_energy_target ? 0. : fine_residual}) :
        std::max({tolerance, cy.force_accuracy / 10, fine_residual});
    const double floor  = energy_stopped ?
                            automatic_estimate_floor(accuracy) :
                            power_of_ten(std::max(1e-8, 100 * accuracy));
    auto         figure = [&](const double x, const double bound) {
      if (std::abs(x) < bound && parameters.test_mode && accuracy > tolerance &&
          !energy_stopped)
        return std::string("below the solve's accuracy (round-off floor)");
      return num_or_below(x, bound, 3);
    };
    // relative to the norms of the solution, or to 1e-3 of those of a strain
    // |u| / L where the solution has (nearly) none (a rigid motion, a probe
    // at rest: below 1e-6 of it, the level of a solve's noise): the ratio of
    // two round-off figures is no figure (output/postprocess.h)
    const double length      = 2 * assembly_extent(system).second;
    const double strain_unit = length > 0 ? d.displacement_norm / length : 0.;
    const double u_max = std::max(res.max_displacement, fres.max_displacement);
    const double energy_ref =
      relative_error_reference(d.energy_norm, strain_unit, 1e-6);
    double e_max = 0;
    for (const auto &body : bodies)
      e_max = std::max(e_max, body->material.youngs_modulus);
    const double stiff_force = e_max * u_max * length;
    const double relative    = energy_ref > 0 ? d.energy / energy_ref : 0.;
    pcout
      << "Error estimate (p-hierarchical, every order + 1 on the same meshes"
      << (parameters.test_mode ? std::string() :
                                 ", " + std::to_string(fine_dofs) + " DoFs, " +
                                   num(estimate_time, 3) + " s")
      << "): relative energy " << figure(relative, floor) << '\n';
    StaticEstimate &est = cy.estimate;
    est.available       = true;
    est.energy          = relative;
    est.energy_floor    = floor;
    est.enriched_dofs   = fine_dofs;
    est.time            = estimate_time;
    est.probes.assign(res.probes.size(),
                      std::numeric_limits<double>::quiet_NaN());
    est.probe_value.assign(res.probes.size(), Tensor<1, 3>());
    est.probe_fine.assign(res.probes.size(), Tensor<1, 3>());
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
              energy_ref > 0 ? d.body_energy[b] / energy_ref : 0.;
            pcout << (b > 0 ? ";" : "") << ' ' << bodies[b]->parameters.name
                  << ' ' << figure(r, floor);
            jb[bodies[b]->parameters.name] = r;
          }
        pcout << '\n';
        je["per_body"] = jb;
      }
    const double se_estimate = fres.strain_energy - res.strain_energy;
    // (the floor only for a strain-free field: 1e-6 of the energy of a strain
    // |u| / L, which a rigid motion inflates)
    const double se_scale    = 0.5 * strain_unit * strain_unit;
    const double se_ref      = fres.strain_energy > 1e-12 * se_scale ?
                                 fres.strain_energy :
                                 std::max(fres.strain_energy, 1e-6 * se_scale);
    const double se_relative = se_ref > 0 ? std::abs(se_estimate) / se_ref : 0.;
    pcout << "Error estimate of the strain energy: relative "
          << figure(se_relative, floor) << '\n';
    je["strain_energy_relative"] = se_relative;
    est.strain_energy            = se_relative;

    // probes: the estimate and, where a reference or an exact field is
    // known, the true error
    std::unique_ptr<ExactSolution> exact;
    if (!parameters.verification.exact_displacement.empty())
      exact = std::make_unique<ExactSolution>(
        parameters.verification.exact_displacement,
        parameters.verification_frame(),
        2 * assembly_extent(system).second);
    std::vector<Effectivity> effectivity;
    if (res.has_exact)
      effectivity.push_back({"energy", d.energy, res.energy_error});
    Json jp = Json::array();
    for (unsigned int i = 0; i < res.probes.size(); ++i)
      {
        const ProbeValue &pv = res.probes[i], &fv = fres.probes[i];
        if (!pv.found || !fv.found)
          continue;
        const double est = (fv.displacement - pv.displacement).norm();
        const double ref = std::max(fv.displacement.norm(), 1e-3 * u_max);
        const double r   = ref > 0 ? est / ref : 0.;
        pcout << "Error estimate of probe " << vec(pv.point) << ": relative "
              << figure(r, floor) << '\n';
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
    Json jr = Json::array();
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
          {f.force.norm(), 1e-2 * fres.force_scale, 1e-6 * stiff_force});
        const double rel = scale > 0 ? (f.force - r.force).norm() / scale : 0.;
        // (a reaction is known to about 10 x the relative residual of the
        // solve: at the round-off floor of f - K u that is far above the
        // solution's own accuracy)
        const double reaction_floor = std::max(
          {floor,
           power_of_ten(100 * accuracy),
           cy.reaction_accuracy > 0 ? power_of_ten(100 * cy.reaction_accuracy) :
                                      0.});
        // (that floor is the measured imbalance: its digits change with the
        // ranks, so in test mode a bound without them)
        pcout << "Error estimate of reaction "
              << bodies[r.body]->parameters.name << '/' << r.condition
              << ": relative "
              << (cy.reaction_accuracy > 0 && rel < reaction_floor &&
                      parameters.test_mode ?
                    "below the reactions' accuracy (" +
                      cy.reaction_accuracy_reason + ")" :
                    figure(rel, reaction_floor))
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

    // honesty, where the truth is known: estimate / true error (printed where
    // both are above the solve's noise)
    const double scale_u = std::max(res.max_displacement, 1e-300);
    Json         jeff    = Json::object();
    std::string  line;
    for (const auto &e : effectivity)
      {
        const double ref =
          e.name == "energy" ? std::max(energy_ref, 1e-300) : scale_u;
        if (!(e.error / ref > floor && e.estimate / ref > floor))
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
      {
        const double ref =
          e.name == "energy" ? std::max(energy_ref, 1e-300) : scale_u;
        if (!range.empty() && e.error / ref > floor &&
            e.estimate / ref > floor &&
            !(e.estimate / e.error >= range[0] &&
              e.estimate / e.error <= range[1]))
          outside += "\n  " + e.name + ": " + num(e.estimate / e.error, 3);
      }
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
    return d.cell_energy;
  }
} // namespace meshtie
