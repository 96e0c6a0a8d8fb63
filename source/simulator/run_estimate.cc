#include <deal.II/base/timer.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/exit_status.h>
#include <meshtie/base/format.h>
#include <meshtie/output/error_estimate.h>
#include <meshtie/output/postprocess.h>
#include <meshtie/solvers/degree_transfer.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/rigid_modes.h>

#include <algorithm>
#include <cmath>

#include "cycle.h"

// The static analysis' estimate of its own discretisation error: the scene
// again with every order raised by one (p-hierarchical), the differences in
// the energy norm and in the quantities the run reports, and, where an exact
// answer is known, how honest the estimate is (its effectivity).
namespace meshtie
{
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
    fine.subdivisions       = cy.subdivisions;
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
        cy.plan.static_method == SolverPlan::StaticMethod::direct ||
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
    stats       = solve_static(*cy.system, prm, cy.plan, solution, &condensed);
    cy.enriched = std::make_unique<Cycle::Enriched>();
    Cycle::Enriched &e = *cy.enriched;
    Timer            wall(comm, true);
    e.cycle   = std::make_unique<Cycle>(cy.index, comm);
    e.failure = quietly([&] {
      build_enriched(cy, *e.cycle);
      e.stats = solve_static(
        *e.cycle->system, prm, e.cycle->plan, e.solution, &e.condensed);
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
            stats =
              solve_static(*cy.system, prm, cy.plan, solution, &condensed);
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
              e.stats = solve_static(
                *e.cycle->system, prm, e.cycle->plan, e.solution, &e.condensed);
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
      // preconditioner (matrix-free whatever 'Type' says: the plan of the
      // cycle, force_matrix_free)
      SolverParameters prm = parameters.solver;
      prm.energy_target    = 0;
      prm.tolerance        = 1e-3 * parameters.solver.tolerance;
      e.stats              = solve_static(
        fine, prm, e.cycle->plan, e.solution, &e.condensed, &level);
    });
  }

  void
  Simulator::complete_enriched(
    Cycle                                                         &cy,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    Json                                                          &je)
  {
    if (!cy.enriched)
      {
        std::string failure;
        if (cy.factorization)
          failure = solve_enriched_two_level(cy, u);
        else
          cy.enriched = std::make_unique<Cycle::Enriched>();
        Cycle::Enriched &enriched = *cy.enriched;
        if (!cy.factorization || !failure.empty())
          {
            // assembled and solved as the scene was (or where the two
            // levels failed: their failure goes into summary.json)
            if (!failure.empty())
              je["two_level_failure"] = failure;
            cy.factorization.reset();
            enriched.cycle = std::make_unique<Cycle>(cy.index, comm);
            failure        = quietly([&] {
              build_enriched(cy, *enriched.cycle);
              enriched.stats = solve_static(*enriched.cycle->system,
                                            parameters.solver,
                                            enriched.cycle->plan,
                                            enriched.solution);
            });
          }
        cy.factorization.reset();
        enriched.accuracy = parameters.solver.tolerance;
        enriched.failure  = failure;
      }
    Cycle::Enriched &enriched = *cy.enriched;
    je["enriched_solve"]      = enriched.stats.method;
    if (enriched.stats.iterative)
      je["enriched_iterations"] = enriched.stats.iterations;
    if (!enriched.failure.empty() || enriched.evaluated)
      return;
    // (otherwise evaluated by the automatic tolerance for the final
    // solutions)
    const Cycle &fine = *enriched.cycle;
    enriched.u_fine.assign(cy.bodies.size(),
                           LinearAlgebra::distributed::Vector<double>());
    enriched.failure = quietly([&] {
      for (unsigned int b = 0; b < cy.bodies.size(); ++b)
        fine.system->extract_body_vector(enriched.solution,
                                         b,
                                         enriched.u_fine[b]);
      enriched.fres = evaluate_static(*fine.system,
                                      enriched.u_fine,
                                      fine.ties->lines,
                                      parameters.verification,
                                      parameters.verification_frame(),
                                      parameters.output.probe_points);
    });
    if (!enriched.failure.empty())
      return;
    enriched.difference =
      energy_difference(*cy.system, u, *fine.system, enriched.u_fine);
    enriched.evaluated = true;
  }

  EstimateScales
  Simulator::estimate_scales(const Cycle           &cy,
                             const StaticResults   &res,
                             const Cycle::Enriched &enriched) const
  {
    // Relative figures below 100 x the accuracy of the two solves (their
    // tolerance, or the relative residual they reached where f - K u hits
    // its round-off floor: thin parts, stiffness contrasts), at least 1e-8,
    // are their noise: printed as a bound, rounded up to a power of ten. At
    // the round-off floor the residual, and so the bound, changes with the
    // machine: in test mode it prints without its digits (with the automatic
    // tolerance, CG stopped on an energy target: the estimates above 20 x it
    // were resolved, the floor is the power of ten below that)
    EstimateScales s;
    s.tolerance                = parameters.solver.tolerance;
    s.test_mode                = parameters.test_mode;
    const double fine_residual = enriched.stats.relative_residual;
    s.energy_stopped = cy.energy_stopped || enriched.stats.met_energy_target;
    s.accuracy =
      s.energy_stopped ?
        std::max({cy.solve_accuracy,
                  enriched.accuracy,
                  cy.energy_stopped ? 0. : cy.force_accuracy / 10,
                  enriched.stats.met_energy_target ? 0. : fine_residual}) :
        std::max({s.tolerance, cy.force_accuracy / 10, fine_residual});
    s.floor = s.energy_stopped ? automatic_estimate_floor(s.accuracy) :
                                 power_of_ten(std::max(1e-8, 100 * s.accuracy));
    // (a reaction is known to about 10 x the relative residual of the
    // solve: at the round-off floor of f - K u that is far above the
    // solution's own accuracy)
    s.reaction_floor = std::max({s.floor,
                                 power_of_ten(100 * s.accuracy),
                                 cy.reaction_accuracy > 0 ?
                                   power_of_ten(100 * cy.reaction_accuracy) :
                                   0.});
    // relative to the norms of the solution, or to 1e-3 of those of a strain
    // |u| / L where the solution has (nearly) none (a rigid motion, a probe
    // at rest: below 1e-6 of it, the level of a solve's noise): the ratio of
    // two round-off figures is no figure (output/postprocess.h)
    const EnergyDifference &d = enriched.difference;
    s.length                  = 2 * assembly_extent(*cy.system).second;
    s.strain_unit = s.length > 0 ? d.displacement_norm / s.length : 0.;
    s.u_max = std::max(res.max_displacement, enriched.fres.max_displacement);
    s.energy_ref = relative_error_reference(d.energy_norm, s.strain_unit, 1e-6);
    double e_max = 0;
    for (const auto &body : cy.bodies)
      e_max = std::max(e_max, body->material.youngs_modulus);
    s.stiff_force = e_max * s.u_max * s.length;
    return s;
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
    Json je;
    je["method"] = "p-hierarchical";
    for (const auto &body : cy.bodies)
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
    Timer        wall(comm, true);
    const double earlier_time = cy.enriched ? cy.enriched->time : 0.;
    complete_enriched(cy, u, je);
    std::unique_ptr<Cycle::Enriched> enriched = std::move(cy.enriched);
    if (!enriched->failure.empty())
      {
        if (parameters.error_estimate.method == Method::p_hierarchical)
          throw ComputationError(
            "the p-hierarchical error estimate ('Method = p-hierarchical' "
            "in subsection Error estimate) could not solve the scene at "
            "p + 1: " +
            enriched->failure);
        pcout
          << "Warning: no error estimate: the scene at p + 1 (the p-hierarchical estimate) "
             "failed: "
          << enriched->failure << '\n';
        je["method"]              = "none";
        je["reason"]              = enriched->failure;
        cy.json["error_estimate"] = je;
        return {};
      }
    wall.stop();
    const double estimate_time = earlier_time + wall.wall_time();

    // ---- what it says, and how honest it is where the truth is known
    const EstimateScales     scales = estimate_scales(cy, res, *enriched);
    std::vector<Effectivity> effectivity;
    report_energy_estimates(cy, res, *enriched, scales, estimate_time, je);
    if (res.has_exact)
      effectivity.push_back(
        {"energy", enriched->difference.energy, res.energy_error});
    report_probe_estimates(cy, res, enriched->fres, scales, effectivity, je);
    report_reaction_estimates(cy, res, enriched->fres, scales, je);
    report_effectivity(cy, res, effectivity, scales, je);
    // the target mode's quantity: its scene at p + 1 kept for
    // target_cancellation(), which a step that may end the run calls
    std::vector<Vector<float>> cells = enriched->difference.cell_energy;
    using TQ                         = TargetAccuracyParameters::Quantity;
    const auto &tp                   = parameters.target;
    if (cy.bodies.size() > 1 &&
        (tp.quantity == TQ::probe || tp.quantity == TQ::strain_energy))
      {
        cy.target_enriched = std::move(enriched);
        cy.target_u        = u;
      }
    return cells;
  }

} // namespace meshtie
