#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/output/output_folder.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "cycle.h"
#include "target_history.h"
#include "target_refinement.h"

// The target-accuracy mode: solve, estimate, refine where the estimate says
// it pays, until the estimated error of the named quantity meets the target
// or a budget ends the run. Per body, the order is raised where the error is
// smooth and the marked cells are split where it is singular (hp); which is
// which is measured: a cell whose indicator fell little when its order was
// raised, or whose children keep much of its error, is singular.
namespace meshtie
{
  namespace
  {
    void
    require_computation(const bool condition, const std::string &message)
    {
      if (!condition)
        throw ComputationError(message);
    }

    /** The estimated relative error of the target's quantity in step @p cy
     * (p-hierarchical, not yet calibrated). */
    double
    target_quantity(const TargetAccuracyParameters &tp,
                    const StaticEstimate           &est,
                    const ModalEstimate            &mest,
                    const unsigned int              expected_rigid_modes)
    {
      using Q             = TargetAccuracyParameters::Quantity;
      const bool of_modes = tp.quantity == Q::frequency;
      double     q        = est.energy;
      if (of_modes)
        {
          require_computation(
            tp.mode < mest.frequency.size(),
            "subsection Target accuracy: the modal analysis returned " +
              std::to_string(mest.frequency.size()) + " modes, not mode " +
              std::to_string(tp.mode + 1));
          q = mest.frequency[tp.mode];
          require_computation(
            std::isfinite(q),
            "subsection Target accuracy: mode " + std::to_string(tp.mode + 1) +
              " is a rigid-body mode (zero frequency), which has no error "
              "to refine for; name an elastic mode (after the " +
              std::to_string(expected_rigid_modes) + " rigid ones)");
        }
      else if (tp.quantity == TargetAccuracyParameters::Quantity::strain_energy)
        q = est.strain_energy;
      else if (tp.quantity == TargetAccuracyParameters::Quantity::probe)
        {
          q = est.probes[tp.probe];
          require_computation(
            std::isfinite(q),
            "subsection Target accuracy: probe " +
              std::to_string(tp.probe + 1) +
              " lies in no body, so its error cannot be estimated; "
              "move the point into a body");
        }
      else if (tp.quantity == TargetAccuracyParameters::Quantity::reaction)
        {
          const auto it = std::find(est.reaction_names.begin(),
                                    est.reaction_names.end(),
                                    tp.reaction);
          require_computation(
            it != est.reaction_names.end(),
            "subsection Target accuracy: the run reports no reaction '" +
              tp.reaction + "'");
          q = est.reactions[it - est.reaction_names.begin()];
        }

      return q;
    }

    /** The target's quantity at p (@p value) and at p + 1 (@p fine) in step
     * @p cy. */
    void
    target_values(const TargetAccuracyParameters &tp,
                  const StaticEstimate           &est,
                  const ModalEstimate            &mest,
                  Tensor<1, 3>                   &value,
                  Tensor<1, 3>                   &fine)
    {
      using Q             = TargetAccuracyParameters::Quantity;
      const bool of_modes = tp.quantity == Q::frequency;
      if (of_modes)
        {
          value[0] = mest.value[tp.mode];
          fine[0]  = mest.enriched[tp.mode];
        }
      else if (tp.quantity == Q::energy || tp.quantity == Q::strain_energy)
        {
          value[0] = est.strain_energy_value;
          fine[0]  = est.strain_energy_fine;
        }
      else if (tp.quantity == Q::probe)
        {
          value = est.probe_value[tp.probe];
          fine  = est.probe_fine[tp.probe];
        }
      else
        {
          const auto i = std::find(est.reaction_names.begin(),
                                   est.reaction_names.end(),
                                   tp.reaction) -
                         est.reaction_names.begin();
          value = est.reaction_value[i];
          fine  = est.reaction_fine[i];
        }
    }

    /**
     * The estimate calibrated by the last two steps: with one effectivity c
     * for both (the error of a step c times its estimate, along the
     * direction the estimate points), Q = Q_k-1 + c est_k-1 = Q_k + c est_k,
     * so c = (Q_k - Q_k-1) / (est_k-1 - est_k). It is taken where the
     * estimate fell by a fifth at least, the values moved the way it
     * pointed, and is kept within [1, 10] (never below the p-hierarchical
     * estimate itself).
     */
    struct Calibration
    {
      Tensor<1, 3> last_value, last_fine;
      /** The factor applied, the last one measured, and the spread of the
       * last two. */
      double factor = 1, measured = 0, spread = 0;

      /** Step @p step's values; the c measured ("" where none was). */
      std::string
      update(const unsigned int  step,
             const Tensor<1, 3> &value,
             const Tensor<1, 3> &fine,
             const bool          energy_norm)
      {
        std::string calibrated_by;
        if (step > 0)
          {
            const Tensor<1, 3> d_prev = last_fine - last_value;
            if (d_prev.norm() > 0)
              {
                const Tensor<1, 3> dir      = d_prev / d_prev.norm();
                const double       est_prev = d_prev * dir,
                             est_now        = (fine - value) * dir;
                const double moved          = (value - last_value) * dir;
                if (est_now >= 0 && est_now < 0.8 * est_prev && moved > 0)
                  {
                    double c = moved / (est_prev - est_now);
                    // the energy norm goes like the square root of the strain
                    // energy's error
                    if (energy_norm)
                      c = std::sqrt(c);
                    // c drifts as the refinement moves the error toward
                    // the singularities (on the split cantilever 1.5 at the
                    // start, 2.6 once the clamp dominates, 1.9 later): the
                    // larger of the last two measured (a step that changes
                    // where the error sits can make c look smaller than it
                    // is), and their difference is the calibration's spread,
                    // which the stop allows for
                    const double before = measured;
                    measured            = c;
                    factor = std::min(10., std::max({1., before, c}));
                    spread =
                      before > 0 ?
                        std::min(0.5,
                                 std::abs(c - before) / std::max(c, before)) :
                        0.;
                    calibrated_by = num(c, 3);
                  }
              }
          }
        last_value = value;
        last_fine  = fine;
        return calibrated_by;
      }
    };

    /** Per body the bodies tied to it (either side), of @p n bodies. */
    std::vector<std::vector<unsigned int>>
    tied_bodies(const Ties *ties, const unsigned int n)
    {
      std::vector<std::vector<unsigned int>> tied(n);
      if (ties)
        for (const auto &pair : ties->pairs)
          {
            tied[pair.slave].push_back(pair.master);
            tied[pair.master].push_back(pair.slave);
          }
      return tied;
    }

    /** The target mode's first line: the quantity, the target, how it
     * refines. */
    std::string
    target_intro(const TargetAccuracyParameters &tp,
                 const std::string              &quantity)
    {
      std::ostringstream o;
      o << "Target accuracy: relative error of the " << quantity << " at most "
        << num(tp.relative_accuracy) << " ("
        << (tp.refinement == TargetAccuracyParameters::Refinement::p ?
              "p-refinement" :
            tp.refinement == TargetAccuracyParameters::Refinement::h ?
              "h-refinement" :
              "hp-refinement")
        << ", Doerfler fraction " << num(tp.marking_fraction) << ")\n";
      return o.str();
    }

    /**
     * Step @p step's estimate of the quantity, calibrated by the steps so
     * far (@p calibration updated; the c it measured in @p calibrated_by, ""
     * where none; the p-hierarchical figure alone in @p raw). A step without
     * its estimate ends the run.
     */
    double
    calibrated_estimate(const TargetAccuracyParameters &tp,
                        const unsigned int              step,
                        const StaticEstimate           &estimate,
                        const ModalEstimate            &modal_estimate,
                        const unsigned int              expected_rigid_modes,
                        Calibration                    &calibration,
                        std::string                    &calibrated_by,
                        double                         &raw)
    {
      using Q             = TargetAccuracyParameters::Quantity;
      const bool of_modes = tp.quantity == Q::frequency;
      require_computation(
        of_modes ? modal_estimate.available : estimate.available,
        "the target mode (subsection Target accuracy) needs the "
        "error estimate of every step, and step " +
          std::to_string(step) + " has none (see above)");
      raw = target_quantity(tp, estimate, modal_estimate, expected_rigid_modes);
      Tensor<1, 3> value, fine;
      target_values(tp, estimate, modal_estimate, value, fine);
      calibrated_by =
        calibration.update(step, value, fine, tp.quantity == Q::energy);
      return raw * calibration.factor;
    }

    /**
     * Whether step @p step, of calibrated estimate @p q, ends the run: the
     * target met with the @p spread of the calibration (@p met), or 'Maximum
     * steps' reached (@p stopped says so); the step's action then, "" where
     * the run goes on. An estimate that meets the target only without the
     * spread is said.
     */
    std::string
    target_step_end(const ConditionalOStream       &pcout,
                    const TargetAccuracyParameters &tp,
                    const unsigned int              step,
                    const double                    q,
                    const double                    spread,
                    bool                           &met,
                    std::string                    &stopped)
    {
      if (q <= tp.relative_accuracy && q * (1 + spread) > tp.relative_accuracy)
        pcout << "Target step " << step
              << ": the estimate meets the target, but not with the spread of "
              << "its calibration (" << percent(spread) << "): one more step\n";
      // (the estimate with the spread of its calibration)
      if (q * (1 + spread) <= tp.relative_accuracy)
        {
          met = true;
          return "target met";
        }
      if (step + 1 >= tp.max_steps)
        {
          stopped =
            "'Maximum steps' = " + std::to_string(tp.max_steps) + " reached";
          return "stopped: " + stopped;
        }
      return "";
    }

    /** Why the next step would exceed a budget of @p tp ("" where it would
     * not): its size and time predicted from this one's. */
    std::string
    budget_stop(const TargetAccuracyParameters &tp,
                const HistoryRow               &row,
                const double                    predicted)
    {
      std::string  stopped;
      const double ratio          = predicted / std::max<double>(row.dofs, 1);
      const double predicted_time = row.step_time * std::pow(ratio, 1.2);
      if (tp.max_dofs > 0 && predicted > tp.max_dofs)
        stopped =
          "the next step would have about " +
          std::to_string((unsigned long long)predicted) +
          " DoFs, more than 'Maximum DoFs' = " + std::to_string(tp.max_dofs);
      else if (tp.max_time > 0 && row.wall + predicted_time > tp.max_time)
        stopped = "the next step would end after about " +
                  num(row.wall + predicted_time, 3) +
                  " s, beyond 'Maximum wall time' = " + num(tp.max_time) + " s";
      return stopped;
    }
    /** Step @p step's line of the log: its DoFs, the estimate (calibrated:
     * how), the true error where known, the time so far. */
    std::string
    target_step_line(const unsigned int step,
                     const HistoryRow  &row,
                     const std::string &quantity,
                     const Calibration &calibration,
                     const std::string &calibrated_by,
                     const bool         test_mode)
    {
      std::ostringstream o;
      o << "Target step " << step << ": " << row.dofs
        << " DoFs, estimated relative error of the " << quantity << ' '
        << num(row.estimate, 3)
        << (row.calibration > 1 ?
              " (p-hierarchical " + num(row.raw, 3) + " x " +
                num(row.calibration, 3) +
                (row.calibration > calibration.factor ?
                   ", the bodies' shares not cancelling (calibration " +
                     num(calibration.factor, 3) + ")" :
                 calibrated_by.empty() ?
                   ", the calibration of an earlier step" :
                   ", calibrated by the last two steps") +
                (calibration.spread > 0 ?
                   ", spread " + percent(calibration.spread) :
                   std::string()) +
                ")" :
              std::string())
        << (row.true_error >= 0 ?
              " (true error " + num(row.true_error, 3) + ")" :
              std::string())
        << (test_mode ? std::string() : ", " + num(row.wall, 3) + " s so far")
        << '\n';
      return o.str();
    }
    /**
     * Step @p step's refinement for the next (marked by the cells'
     * indicators over all bodies, collective; @p ties: the scene's, or
     * nullptr): its action in @p row,
     * printed; the budget the next step would exceed ("" where none; then
     * the action says it was not run).
     */
    std::string
    refine_for_next_step(const ConditionalOStream                 &pcout,
                         TargetRefinement                         &refinement,
                         const TargetAccuracyParameters           &tp,
                         const std::vector<std::unique_ptr<Body>> &bodies,
                         const Ties                               *ties,
                         const std::vector<Vector<float>>         &indicators,
                         const unsigned int                        step,
                         HistoryRow                               &row,
                         const MPI_Comm                            comm)
    {
      require_computation(
        indicators.size() == bodies.size(),
        "the target mode found no cell indicators of the error estimate");
      const auto cells     = gather_indicators(bodies, indicators, comm);
      double     predicted = 0;
      // (the bodies tied to each: a body whose error is held at a joint)
      row.action = refinement.refine(bodies,
                                     cells,
                                     tied_bodies(ties, bodies.size()),
                                     predicted);
      pcout << "Target step " << step << " refines: " << row.action << '\n';
      // ---- budgets: the next step, predicted from this one
      const std::string stopped = budget_stop(tp, row, predicted);
      if (!stopped.empty())
        row.action += " (not run: " + stopped + ")";
      return stopped;
    }
  } // namespace

  HistoryRow
  Simulator::target_history_row(const Simulator::Cycle         &cy,
                                const unsigned int              step,
                                const double                    estimate,
                                const double                    raw,
                                const double                    calibration,
                                const double                    wall,
                                const double                    step_time,
                                const std::vector<CycleRecord> &records) const
  {
    const TargetAccuracyParameters &tp = parameters.target;
    const unsigned int              nb = parameters.bodies.size();
    const bool                      of_modes =
      tp.quantity == TargetAccuracyParameters::Quantity::frequency;
    const StaticEstimate &est  = cy.estimate;
    const ModalEstimate  &mest = cy.modal_estimate;
    HistoryRow            row;
    row.step          = step;
    row.dofs          = cy.system->dof_map.n_dofs();
    row.enriched_dofs = of_modes ? mest.enriched_dofs : est.enriched_dofs;
    row.wall          = wall;
    row.step_time     = step_time;
    row.estimate      = estimate;
    row.raw           = raw;
    row.calibration   = calibration;
    row.energy =
      of_modes ? std::numeric_limits<double>::quiet_NaN() : est.energy;
    for (unsigned int b = 0; b < nb; ++b)
      {
        row.cells += cy.bodies[b]->n_cells();
        row.degrees += (b > 0 ? " " : "") + cy.bodies[b]->parameters.name +
                       ":" + std::to_string(cy.bodies[b]->fe.degree);
      }
    const auto &refs = parameters.verification.reference_frequencies;
    if (of_modes && tp.mode < refs.size() && refs[tp.mode] > 0)
      row.true_error =
        std::abs(mest.value[tp.mode] - refs[tp.mode]) / refs[tp.mode];
    const CycleRecord &rec = records.empty() ? CycleRecord() : records.back();
    if (tp.quantity == TargetAccuracyParameters::Quantity::energy &&
        !parameters.verification.exact_displacement.empty())
      row.true_error = rec.energy;
    // a probe against the exact field, or against its reference
    if (tp.quantity == TargetAccuracyParameters::Quantity::probe &&
        tp.probe < est.probe_known.size() && est.probe_known[tp.probe] &&
        est.probe_exact[tp.probe].norm() > 0)
      row.true_error =
        (est.probe_value[tp.probe] - est.probe_exact[tp.probe]).norm() /
        est.probe_exact[tp.probe].norm();
    else if (tp.quantity == TargetAccuracyParameters::Quantity::probe &&
             tp.probe < parameters.verification.probe_references.size() &&
             rec.probe_found[tp.probe])
      {
        const Tensor<1, 3> &ref =
          parameters.verification.probe_references[tp.probe];
        row.true_error = (rec.probes[tp.probe] - ref).norm() / ref.norm();
      }
    return row;
  }

  void
  Simulator::run_target(Json &cycles, std::vector<CycleRecord> &records)
  {
    const TargetAccuracyParameters &tp       = parameters.target;
    const unsigned int              nb       = parameters.bodies.size();
    const std::string               quantity = tp.quantity_name();
    using Q = TargetAccuracyParameters::Quantity;
    // a frequency: every step is a modal analysis (after the static one, if
    // any), its estimate and cell indicators those of the mode
    const bool              of_modes = tp.quantity == Q::frequency;
    TargetRefinement        refinement(tp, nb, comm);
    std::vector<HistoryRow> history;
    Calibration             calibration;
    Timer                   run_time(comm, true);
    std::unique_ptr<Cycle>  last;
    std::string             stopped;
    bool                    met = false;
    pcout << target_intro(tp, quantity);

    for (unsigned int step = 0;; ++step)
      {
        auto cy                = std::make_unique<Cycle>(step, comm);
        cy->global_refinements = 0;
        cy->degree_increase    = refinement.degree_increase;
        cy->adaptive           = refinement.adaptive;
        cy->grading            = refinement.grading;
        cy->subdivisions       = refinement.subdivisions;
        Timer step_time(comm, true);
        pcout << "Target step " << step << '\n';
        run_target_step(*cy, records);
        step_time.stop();
        std::string  calibrated_by;
        double       raw    = 0;
        double       q      = calibrated_estimate(tp,
                                       step,
                                       cy->estimate,
                                       cy->modal_estimate,
                                       cy->expected_rigid_modes,
                                       calibration,
                                       calibrated_by,
                                       raw);
        const double spread = calibration.spread;
        // a step that would end the run: the bodies' shares of the
        // quantity's change at p + 1 must not cancel (where they do, the sum
        // of their magnitudes is the estimate, if it is larger)
        double factor = calibration.factor;
        if (q * (1 + spread) <= tp.relative_accuracy)
          {
            factor = target_cancellation(*cy, step, raw, factor);
            q      = raw * factor;
          }
        cy->target_enriched.reset();
        cy->target_u.clear();
        HistoryRow row = target_history_row(*cy,
                                            step,
                                            q,
                                            raw,
                                            factor,
                                            run_time.wall_time(),
                                            step_time.wall_time(),
                                            records);
        pcout << target_step_line(step,
                                  row,
                                  quantity,
                                  calibration,
                                  calibrated_by,
                                  parameters.test_mode);
        cy->json["target_estimate"] = q;
        const std::string end =
          target_step_end(pcout, tp, step, q, spread, met, stopped);
        if (!end.empty())
          {
            row.action = end;
            history.push_back(row);
            last = std::move(cy);
            break;
          }

        stopped = refine_for_next_step(pcout,
                                       refinement,
                                       tp,
                                       cy->bodies,
                                       cy->ties.get(),
                                       cy->error_indicator,
                                       step,
                                       row,
                                       comm);
        history.push_back(row);
        if (!stopped.empty())
          {
            last = std::move(cy);
            break;
          }
        // the next step builds its scene anew: free this one's
        cy->json["phases"] = cy->phases;
        cycles.push_back(cy->json);
        cy.reset();
      }

    report_target(history, met, stopped);
    // the modes of the final discretisation (a frequency's steps made them:
    // the last one's are checked against the references now)
    if (parameters.modal && !of_modes)
      run_modal_analysis(*last);
    if (of_modes)
      check_reference_frequencies(*last);
    last->json["phases"] = last->phases;
    cycles.push_back(last->json);
  }

  void
  Simulator::run_target_step(Cycle &cy, std::vector<CycleRecord> &records)
  {
    const TargetAccuracyParameters &tp = parameters.target;
    in_phase("building the meshes", [&] { build_bodies(cy); });
    in_phase("distributing the DoFs", [&] { build_system(cy); });
    in_phase("building the ties", [&] { build_ties(cy); });
    in_phase("checking the supports", [&] { check_supports(cy); });
    in_phase("assembling the stiffness matrix", [&] { assemble_system(cy); });
    if (parameters.statics)
      in_phase("the static analysis",
               [&] { records.push_back(run_static(cy)); });
    if (tp.quantity == TargetAccuracyParameters::Quantity::frequency)
      {
        cy.indicator_mode     = tp.mode;
        cy.defer_modal_checks = true;
        run_modal_analysis(cy);
      }
  }

  void
  Simulator::report_target(const std::vector<HistoryRow> &history,
                           const bool                     met,
                           const std::string             &stopped)
  {
    const std::string  quantity = parameters.target.quantity_name();
    const HistoryTexts texts =
      history_texts(history, quantity, parameters.test_mode);
    pcout << texts.table.str();
    folder->write("target-history.csv", texts.csv.str());
    folder->write("target-history.svg",
                  history_svg(history,
                              parameters.target.relative_accuracy,
                              quantity));
    Json jt;
    jt["quantity"]          = quantity;
    jt["relative_accuracy"] = parameters.target.relative_accuracy;
    jt["met"]               = met;
    if (!stopped.empty())
      jt["stopped"] = stopped;
    jt["history"]              = texts.json;
    summary["target_accuracy"] = jt;
    if (met)
      pcout << "Target accuracy met: estimated relative error of the "
            << quantity << ' ' << num(history.back().estimate, 3)
            << " <= " << num(parameters.target.relative_accuracy) << " in "
            << history.size() << " step" << (history.size() > 1 ? "s" : "")
            << ", " << history.back().dofs << " DoFs\n";
    // where the answer is known, the target is checked against the truth
    // too (the reference's own accuracy allowed): an estimate that met the
    // target while the error did not under-estimated it
    const double truth  = history.back().true_error;
    const double target = parameters.target.relative_accuracy;
    if (met && truth >= 0)
      {
        const bool within =
          truth <= target + parameters.verification.reference_accuracy;
        pcout << "Target accuracy against the known answer: true relative "
                 "error "
              << num(truth, 3) << (within ? " <= " : " > ") << num(target)
              << (within ? " (verified)" :
                           ": the estimate under-estimated it by " +
                             num(truth / history.back().estimate, 3) + " x")
              << '\n';
        jt["true_error_within_target"] = within;
        summary["target_accuracy"]     = jt;
        if (!within)
          target_verification_failure =
            "the target accuracy was met by the estimate (" +
            num(history.back().estimate, 3) +
            ") but not by the true error of the " + quantity + " (" +
            num(truth, 3) + " > " + num(target) +
            "): the estimate under-estimated the error. Ask for a smaller "
            "'Relative accuracy', or report the scene.";
      }
    if (!met)
      {
        const std::string message =
          "the target accuracy was not met: estimated relative error of the " +
          quantity + ' ' + num(history.back().estimate, 3) + " > " +
          num(parameters.target.relative_accuracy) + " after " +
          std::to_string(history.size()) + " steps; " + stopped +
          ". Raise the budget (subsection Target accuracy) or ask for less.";
        if (parameters.target.fail_if_not_met)
          target_failure = message;
        else
          pcout << "Warning: " << message << '\n';
      }
  }
} // namespace meshtie
