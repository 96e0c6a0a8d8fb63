#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/output/output_folder.h>

#include <boost/serialization/string.hpp>
#include <boost/serialization/vector.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <map>
#include <numeric>
#include <sstream>

#include "cycle.h"
#include "target_history.h"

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
    /** Every body's cells of every rank: CellId and indicator (deterministic
     * order). */
    struct CellIndicators
    {
      std::vector<std::string> ids;
      std::vector<float>       eta;
    };

    /** The CellId string of the parent ("c_n:ab" -> "c_n-1:a"), "" for a coarse
     * cell. */
    std::string
    parent_id(const std::string &id)
    {
      const std::size_t u = id.find('_'), c = id.find(':');
      if (u == std::string::npos || c == std::string::npos)
        return "";
      const int n = std::stoi(id.substr(u + 1, c - u - 1));
      if (n <= 0)
        return "";
      return id.substr(0, u) + "_" + std::to_string(n - 1) + ":" +
             id.substr(c + 1, n - 1);
    }

    /** The last step's action on a body. */
    enum class Action
    {
      none,
      p,
      h,
      grade
    };

    std::string
    percent(const double x)
    {
      return std::to_string(int(std::lround(100 * x))) + " %";
    }

    /**
     * Where a box body's singular marked error lies at its faces (a face
     * whose cells hold three quarters of it, or both faces of an axis a
     * quarter each and three quarters together), the 'Grading' that makes
     * the box a geometric mesh toward them: its cells' sizes halving from
     * cell to cell toward the faces (as hp-FEM grades toward singular edges
     * and corners; the hand-tuned meshes of doc/split-cantilever.txt have
     * factors 0.46-0.55), if that grades the box more than it is. It adds no
     * DoFs. Returns the new 'Grading' and the history's words, or empty
     * words where no face qualifies. The same on every rank (the shares are
     * summed over all).
     */
    std::pair<std::string, std::string>
    grade_toward_singular_faces(
      const Body                          &body,
      const std::map<std::string, double> &singular_e2,
      const MPI_Comm                       comm)
    {
      const MeshParameters &m = body.parameters.mesh;
      std::vector<double>   share(7, 0.);
      for (const auto &cell : body.triangulation->active_cell_iterators())
        if (cell->is_locally_owned())
          {
            const auto it = singular_e2.find(cell->id().to_string());
            if (it == singular_e2.end())
              continue;
            share[6] += it->second;
            for (const auto f : cell->face_indices())
              if (cell->face(f)->at_boundary() &&
                  cell->face(f)->boundary_id() < 6)
                share[cell->face(f)->boundary_id()] += it->second;
          }
      for (auto &x : share)
        x = Utilities::MPI::sum(x, comm);
      if (!(share[6] > 0))
        return {};
      static const std::array<const char *, 6> names = {
        {"x0", "x1", "y0", "y1", "z0", "z1"}};
      std::array<bool, 6> at{{false, false, false, false, false, false}};
      for (unsigned int d = 0; d < 3; ++d)
        {
          const double s0 = share[2 * d] / share[6],
                       s1 = share[2 * d + 1] / share[6];
          at[2 * d]       = s0 >= 0.75 || (s0 >= 0.25 && s0 + s1 >= 0.75);
          at[2 * d + 1]   = s1 >= 0.75 || (s1 >= 0.25 && s0 + s1 >= 0.75);
        }
      std::array<double, 6> ratio = m.box_grading();
      std::string           toward;
      for (unsigned int d = 0; d < 3; ++d)
        {
          const unsigned int n    = m.subdivisions[d];
          const bool         both = (at[2 * d] || ratio[2 * d] > 0) &&
                            (at[2 * d + 1] || ratio[2 * d + 1] > 0);
          if (n < (both ? 4u : 2u))
            continue;
          for (unsigned int side = 0; side < 2; ++side)
            if (at[2 * d + side])
              {
                // the cells along the axis toward this face: all, or its half
                const unsigned int k =
                  both ? (side == 0 ? (n + 1) / 2 : n / 2) : n;
                const double to = std::pow(0.5, double(k) - 1);
                const double now =
                  ratio[2 * d + side] > 0 ? ratio[2 * d + side] : 1.;
                if (k >= 2 && to < now * (1 - 1e-9))
                  {
                    ratio[2 * d + side] = to;
                    toward += (toward.empty() ? "" : ", ") +
                              std::string(names[2 * d + side]) +
                              " (its cells there hold " +
                              percent(share[2 * d + side] / share[6]) +
                              " of the singular marked error)";
                  }
              }
        }
      if (toward.empty())
        return {};
      return {MeshParameters::box_grading_text(ratio),
              body.parameters.name + ": graded toward " + toward +
                ", cell sizes halving toward the face"};
    }

    void
    require_computation(const bool condition, const std::string &message)
    {
      if (!condition)
        throw ComputationError(message);
    }
  } // namespace

  void
  Simulator::run_target(Json &cycles, std::vector<CycleRecord> &records)
  {
    const TargetAccuracyParameters &tp       = parameters.target;
    const unsigned int              nb       = parameters.bodies.size();
    const std::string               quantity = tp.quantity_name();
    using Q = TargetAccuracyParameters::Quantity;
    // a frequency: every step is a modal analysis (after the static one, if
    // any), its estimate and cell indicators those of the mode
    const bool                of_modes = tp.quantity == Q::frequency;
    std::vector<unsigned int> degree_increase(nb, 0);
    std::vector<std::vector<AdaptiveStep>> adaptive(nb);
    std::vector<Action>                    last_action(nb, Action::none);
    // a box's 'Grading' as this mode set it ("" = the body's own)
    std::vector<std::string> grading(nb);
    // the last step's indicators ("body:cell id" -> eta) and the cells found
    // singular
    std::map<std::string, float> eta_before;
    std::map<std::string, bool>  singular;
    std::vector<HistoryRow>      history;
    // the quantity at p and at p + 1 of the last step, and the calibration
    // of the estimate (the last value measured)
    Tensor<1, 3> last_value, last_fine;
    double       calibration = 1, measured_calibration = 0, spread = 0;
    Timer        run_time(comm, true);
    std::unique_ptr<Cycle> last;
    std::string            stopped;
    bool                   met = false;
    pcout << "Target accuracy: relative error of the " << quantity
          << " at most " << num(tp.relative_accuracy) << " ("
          << (tp.refinement == TargetAccuracyParameters::Refinement::p ?
                "p-refinement" :
              tp.refinement == TargetAccuracyParameters::Refinement::h ?
                "h-refinement" :
                "hp-refinement")
          << ", Doerfler fraction " << num(tp.marking_fraction) << ")\n";

    for (unsigned int step = 0;; ++step)
      {
        auto cy                = std::make_unique<Cycle>(step, comm);
        cy->global_refinements = 0;
        cy->degree_increase    = degree_increase;
        cy->adaptive           = adaptive;
        cy->grading            = grading;
        Timer step_time(comm, true);
        pcout << "Target step " << step << '\n';
        in_phase("building the meshes", [&] { build_bodies(*cy); });
        in_phase("distributing the DoFs", [&] { build_system(*cy); });
        in_phase("building the ties", [&] { build_ties(*cy); });
        in_phase("checking the supports", [&] { check_supports(*cy); });
        in_phase("assembling the stiffness matrix",
                 [&] { assemble_system(*cy); });
        if (parameters.statics)
          in_phase("the static analysis",
                   [&] { records.push_back(run_static(*cy)); });
        if (of_modes)
          {
            cy->indicator_mode     = tp.mode;
            cy->defer_modal_checks = true;
            run_modal_analysis(*cy);
          }
        step_time.stop();
        const StaticEstimate &est  = cy->estimate;
        const ModalEstimate  &mest = cy->modal_estimate;
        require_computation(
          of_modes ? mest.available : est.available,
          "the target mode (subsection Target accuracy) needs the "
          "error estimate of every step, and step " +
            std::to_string(step) + " has none (see above)");
        double q = est.energy;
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
              "subsection Target accuracy: mode " +
                std::to_string(tp.mode + 1) +
                " is a rigid-body mode (zero frequency), which has no error "
                "to refine for; name an elastic mode (after the " +
                std::to_string(cy->expected_rigid_modes) + " rigid ones)");
          }
        else if (tp.quantity ==
                 TargetAccuracyParameters::Quantity::strain_energy)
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

        // ---- the estimate calibrated by the last two steps: with one
        // effectivity c for both (the error of a step c times its estimate,
        // along the direction the estimate points), Q = Q_k-1 + c est_k-1 =
        // Q_k + c est_k, so c = (Q_k - Q_k-1) / (est_k-1 - est_k). It is taken
        // where the estimate fell by a fifth at least, the values moved the
        // way it pointed, and is kept within [1, 10] (never below the
        // p-hierarchical estimate itself)
        Tensor<1, 3> value, fine;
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
                    if (tp.quantity == Q::energy)
                      c = std::sqrt(c);
                    // c drifts as the refinement moves the error toward
                    // the singularities (on the split cantilever 1.5 at the
                    // start, 2.6 once the clamp dominates, 1.9 later): the
                    // larger of the last two measured (a step that changes
                    // where the error sits can make c look smaller than it
                    // is), and their difference is the calibration's spread,
                    // which the stop allows for
                    const double before  = measured_calibration;
                    measured_calibration = c;
                    calibration = std::min(10., std::max({1., before, c}));
                    spread =
                      before > 0 ?
                        std::min(0.5,
                                 std::abs(c - before) / std::max(c, before)) :
                        0.;
                    calibrated_by = num(c, 3);
                  }
              }
          }
        last_value       = value;
        last_fine        = fine;
        const double raw = q;
        q *= calibration;

        // ---- the history
        HistoryRow row;
        row.step          = step;
        row.dofs          = cy->system->dof_map.n_dofs();
        row.enriched_dofs = of_modes ? mest.enriched_dofs : est.enriched_dofs;
        row.wall          = run_time.wall_time();
        row.step_time     = step_time.wall_time();
        row.estimate      = q;
        row.raw           = raw;
        row.calibration   = calibration;
        row.energy =
          of_modes ? std::numeric_limits<double>::quiet_NaN() : est.energy;
        for (unsigned int b = 0; b < nb; ++b)
          {
            row.cells += cy->bodies[b]->n_cells();
            row.degrees += (b > 0 ? " " : "") + cy->bodies[b]->parameters.name +
                           ":" + std::to_string(cy->bodies[b]->fe.degree);
          }
        const auto &refs = parameters.verification.reference_frequencies;
        if (of_modes && tp.mode < refs.size() && refs[tp.mode] > 0)
          row.true_error =
            std::abs(mest.value[tp.mode] - refs[tp.mode]) / refs[tp.mode];
        const CycleRecord &rec =
          records.empty() ? CycleRecord() : records.back();
        if (tp.quantity == TargetAccuracyParameters::Quantity::energy &&
            !parameters.verification.exact_displacement.empty())
          row.true_error = rec.energy;
        if (tp.quantity == TargetAccuracyParameters::Quantity::probe &&
            tp.probe < parameters.verification.probe_references.size() &&
            rec.probe_found[tp.probe])
          {
            const Tensor<1, 3> &ref =
              parameters.verification.probe_references[tp.probe];
            row.true_error = (rec.probes[tp.probe] - ref).norm() / ref.norm();
          }
        pcout << "Target step " << step << ": " << row.dofs
              << " DoFs, estimated relative error of the " << quantity << ' '
              << num(q, 3)
              << (calibration > 1 ?
                    " (p-hierarchical " + num(raw, 3) + " x " +
                      num(calibration, 3) +
                      (calibrated_by.empty() ?
                         ", the calibration of an earlier step" :
                         ", calibrated by the last two steps") +
                      (spread > 0 ? ", spread " + percent(spread) :
                                    std::string()) +
                      ")" :
                    std::string())
              << (row.true_error >= 0 ?
                    " (true error " + num(row.true_error, 3) + ")" :
                    std::string())
              << (parameters.test_mode ? std::string() :
                                         ", " + num(row.wall, 3) + " s so far")
              << '\n';
        cy->json["target_estimate"] = q;
        if (q <= tp.relative_accuracy &&
            q * (1 + spread) > tp.relative_accuracy)
          pcout
            << "Target step " << step
            << ": the estimate meets the target, but not with the spread of "
            << "its calibration (" << percent(spread) << "): one more step\n";

        const bool last_step_allowed = step + 1 < tp.max_steps;
        // (the estimate with the spread of its calibration)
        if (q * (1 + spread) <= tp.relative_accuracy)
          {
            met        = true;
            row.action = "target met";
            history.push_back(row);
            last = std::move(cy);
            break;
          }
        if (!last_step_allowed)
          {
            stopped =
              "'Maximum steps' = " + std::to_string(tp.max_steps) + " reached";
            row.action = "stopped: " + stopped;
            history.push_back(row);
            last = std::move(cy);
            break;
          }

        require_computation(
          cy->error_indicator.size() == nb,
          "the target mode found no cell indicators of the error estimate");
        // ---- every cell's indicator, from all ranks
        std::vector<CellIndicators> cells(nb);
        for (unsigned int b = 0; b < nb; ++b)
          {
            CellIndicators mine;
            for (const auto &cell :
                 cy->bodies[b]->triangulation->active_cell_iterators())
              if (cell->is_locally_owned())
                {
                  mine.ids.push_back(cell->id().to_string());
                  mine.eta.push_back(
                    cy->error_indicator[b][cell->active_cell_index()]);
                }
            const auto all_ids = Utilities::MPI::all_gather(comm, mine.ids);
            const auto all_eta = Utilities::MPI::all_gather(comm, mine.eta);
            for (unsigned int r = 0; r < all_ids.size(); ++r)
              {
                cells[b].ids.insert(cells[b].ids.end(),
                                    all_ids[r].begin(),
                                    all_ids[r].end());
                cells[b].eta.insert(cells[b].eta.end(),
                                    all_eta[r].begin(),
                                    all_eta[r].end());
              }
          }

        // ---- singular or smooth, where the last step measured it: after a
        // p-step a cell whose indicator fell by less than 'rho_p' is
        // singular; after an h-step a child that keeps more than twice the
        // share 2^-p of a smooth error (of its parent's, spread evenly) is
        std::map<std::string, float> eta_now;
        for (unsigned int b = 0; b < nb; ++b)
          {
            const unsigned int p = cy->bodies[b]->fe.degree;
            for (unsigned int i = 0; i < cells[b].ids.size(); ++i)
              {
                const std::string key =
                  std::to_string(b) + ":" + cells[b].ids[i];
                eta_now[key] = cells[b].eta[i];
                if (last_action[b] == Action::p)
                  {
                    const auto it = eta_before.find(key);
                    if (it != eta_before.end() && it->second > 0)
                      singular[key] = cells[b].eta[i] > 0.6 * it->second;
                  }
                else if (last_action[b] == Action::h &&
                         eta_before.count(key) == 0)
                  {
                    const auto it = eta_before.find(std::to_string(b) + ":" +
                                                    parent_id(cells[b].ids[i]));
                    if (it != eta_before.end() && it->second > 0)
                      singular[key] =
                        cells[b].eta[i] > 2 * std::pow(2., -double(p)) *
                                            it->second / std::sqrt(8.);
                  }
              }
          }
        eta_before.swap(eta_now);
        auto is_singular = [&](const unsigned int b, std::string id) {
          for (; !id.empty(); id = parent_id(id))
            {
              const auto it = singular.find(std::to_string(b) + ":" + id);
              if (it != singular.end())
                return it->second;
            }
          return false;
        };

        // ---- Doerfler marking over the assembly
        std::vector<std::pair<float, std::pair<unsigned int, unsigned int>>>
               all;
        double total = 0;
        for (unsigned int b = 0; b < nb; ++b)
          for (unsigned int i = 0; i < cells[b].eta.size(); ++i)
            {
              all.push_back({cells[b].eta[i], {b, i}});
              total += double(cells[b].eta[i]) * cells[b].eta[i];
            }
        std::stable_sort(all.begin(),
                         all.end(),
                         [](const auto &a, const auto &b) {
                           return a.first > b.first;
                         });
        // (with the cells whose indicator equals the last one's but for
        // round-off: a symmetric partner is split with it, on any number of
        // ranks)
        double sum = 0, cut = 0;
        for (const auto &c : all)
          {
            if (sum >= tp.marking_fraction * total)
              break;
            cut = c.first;
            sum += double(c.first) * c.first;
          }
        std::vector<std::vector<unsigned int>> marked(nb);
        for (const auto &c : all)
          if (c.first >= (1 - 1e-4) * cut && c.first > 0)
            marked[c.second.first].push_back(c.second.second);

        // ---- per body: its order, or its cells
        std::string         action;
        double              predicted = 0;
        std::vector<Action> now(nb, Action::none);
        for (unsigned int b = 0; b < nb; ++b)
          {
            const Body        &body   = *cy->bodies[b];
            const unsigned int p      = body.fe.degree;
            const double       dofs_b = body.dof_handler.n_dofs();
            predicted += dofs_b;
            if (marked[b].empty())
              continue;
            double                        e_singular = 0, e_smooth = 0;
            std::vector<std::string>      singular_cells, all_cells;
            std::map<std::string, double> singular_e2;
            for (const unsigned int i : marked[b])
              {
                const double e2 = double(cells[b].eta[i]) * cells[b].eta[i];
                all_cells.push_back(cells[b].ids[i]);
                if (is_singular(b, cells[b].ids[i]))
                  {
                    e_singular += e2;
                    singular_cells.push_back(cells[b].ids[i]);
                    singular_e2[cells[b].ids[i]] = e2;
                  }
                else
                  e_smooth += e2;
              }
            const bool  can_raise = p < 7;
            Action      choice    = Action::p;
            std::string why;
            if (tp.refinement == TargetAccuracyParameters::Refinement::h)
              choice = Action::h;
            else if (tp.refinement == TargetAccuracyParameters::Refinement::p)
              choice = can_raise ? Action::p : Action::h;
            else if (e_singular > e_smooth || !can_raise)
              {
                choice = Action::h;
                why    = can_raise ?
                           percent(e_singular / (e_singular + e_smooth)) +
                          " of its marked error singular" :
                           "p = 7 is the highest order with an estimate";
              }
            else
              why = percent(e_smooth / (e_singular + e_smooth)) +
                    " of its marked error smooth";
            std::string what;
            // ---- singular error at a box's faces: first the box graded
            // toward them (no new DoFs), then its cells split
            if (choice == Action::h &&
                tp.refinement ==
                  TargetAccuracyParameters::Refinement::automatic &&
                e_singular > 0 &&
                body.parameters.mesh.source == MeshParameters::Source::box)
              {
                const auto graded =
                  grade_toward_singular_faces(body, singular_e2, comm);
                if (!graded.second.empty())
                  {
                    choice     = Action::grade;
                    grading[b] = graded.first;
                    what       = graded.second;
                  }
              }
            if (choice == Action::grade)
              ;
            else if (choice == Action::p)
              {
                degree_increase[b] += 1;
                predicted += dofs_b * (std::pow((p + 2.) / (p + 1.), 3) - 1);
                what = body.parameters.name + ": p " + std::to_string(p) +
                       " -> " + std::to_string(p + 1);
              }
            else
              {
                const auto &chosen =
                  (tp.refinement ==
                     TargetAccuracyParameters::Refinement::automatic &&
                   can_raise) ?
                    singular_cells :
                    all_cells;
                // (refinement that ends on a tied face leaves hanging nodes
                // there, which the ties take)
                AdaptiveStep s;
                s.refine.reserve(chosen.size());
                for (const auto &id : chosen)
                  s.refine.emplace_back(id);
                predicted += 7. * s.refine.size() * 3 * p * p * p;
                what = body.parameters.name + ": h, " +
                       std::to_string(s.refine.size()) + " of " +
                       std::to_string(cells[b].ids.size()) + " cells";
                adaptive[b].push_back(std::move(s));
              }
            now[b] = choice;
            action += (action.empty() ? "" : "; ") + what +
                      (why.empty() ? "" : " (" + why + ")");
          }
        last_action = now;
        row.action  = action;
        history.push_back(row);
        pcout << "Target step " << step << " refines: " << action << '\n';

        // ---- budgets: the next step, predicted from this one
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
                    " s, beyond 'Maximum wall time' = " + num(tp.max_time) +
                    " s";
        if (!stopped.empty())
          {
            history.back().action += " (not run: " + stopped + ")";
            last = std::move(cy);
            break;
          }
        // the next step builds its scene anew: free this one's
        cy->json["phases"] = cy->phases;
        cycles.push_back(cy->json);
        cy.reset();
      }

    // ---- the history: log, CSV and plot, summary
    pcout << "Target accuracy history (" << quantity << "):\n"
          << "  step        DoFs  enriched   cells  orders"
          << std::string(8, ' ') << (parameters.test_mode ? "" : "   wall[s]")
          << "  p-hierarch.  x calib.  estimate   true error  refinement\n";
    std::ostringstream csv;
    csv
      << "step,dofs,enriched_dofs,cells,orders,wall_s,step_s,p_hierarchical,calibration,estimate,energy_estimate,true_error,refinement\n";
    Json jh = Json::array();
    for (const auto &r : history)
      {
        std::ostringstream o;
        o << "  " << std::setw(4) << r.step << "  " << std::setw(10) << r.dofs
          << "  " << std::setw(8) << r.enriched_dofs << "  " << std::setw(6)
          << r.cells << "  " << std::left << std::setw(18) << r.degrees
          << std::right;
        if (!parameters.test_mode)
          o << "  " << std::setw(8) << num(r.wall, 3);
        o << "  " << std::setw(11) << num(r.raw, 3) << "  " << std::setw(8)
          << num(r.calibration, 3) << "  " << std::setw(9) << num(r.estimate, 3)
          << "  " << std::setw(10)
          << (r.true_error >= 0 ? num(r.true_error, 3) : std::string("-"))
          << "  " << r.action;
        pcout << o.str() << '\n';
        csv << r.step << ',' << r.dofs << ',' << r.enriched_dofs << ','
            << r.cells << ",\"" << r.degrees << "\","
            << (parameters.test_mode ? 0. : r.wall) << ','
            << (parameters.test_mode ? 0. : r.step_time) << ',' << r.raw << ','
            << r.calibration << ',' << r.estimate << ','
            << (std::isfinite(r.energy) ? num(r.energy, 6) : std::string())
            << ',' << (r.true_error >= 0 ? std::to_string(r.true_error) : "")
            << ",\"" << r.action << "\"\n";
        Json j;
        j["step"]           = r.step;
        j["dofs"]           = r.dofs;
        j["enriched_dofs"]  = r.enriched_dofs;
        j["cells"]          = r.cells;
        j["orders"]         = r.degrees;
        j["wall_time_s"]    = r.wall;
        j["estimate"]       = r.estimate;
        j["p_hierarchical"] = r.raw;
        j["calibration"]    = r.calibration;
        if (std::isfinite(r.energy))
          j["energy_estimate"] = r.energy;
        if (r.true_error >= 0)
          j["true_error"] = r.true_error;
        j["refinement"] = r.action;
        jh.push_back(j);
      }
    folder->write("target-history.csv", csv.str());
    folder->write("target-history.svg",
                  history_svg(history, tp.relative_accuracy, quantity));
    Json jt;
    jt["quantity"]          = quantity;
    jt["relative_accuracy"] = tp.relative_accuracy;
    jt["met"]               = met;
    if (!stopped.empty())
      jt["stopped"] = stopped;
    jt["history"]              = jh;
    summary["target_accuracy"] = jt;
    if (met)
      pcout << "Target accuracy met: estimated relative error of the "
            << quantity << ' ' << num(history.back().estimate, 3)
            << " <= " << num(tp.relative_accuracy) << " in " << history.size()
            << " step" << (history.size() > 1 ? "s" : "") << ", "
            << history.back().dofs << " DoFs\n";
    else
      {
        const std::string message =
          "the target accuracy was not met: estimated relative error of the " +
          quantity + ' ' + num(history.back().estimate, 3) + " > " +
          num(tp.relative_accuracy) + " after " +
          std::to_string(history.size()) + " steps; " + stopped +
          ". Raise the budget (subsection Target accuracy) or ask for less.";
        if (tp.fail_if_not_met)
          target_failure = message;
        else
          pcout << "Warning: " << message << '\n';
      }
    // the modes of the final discretisation (a frequency's steps made them:
    // the last one's are checked against the references now)
    if (parameters.modal && !of_modes)
      run_modal_analysis(*last);
    if (of_modes)
      check_reference_frequencies(*last);
    last->json["phases"] = last->phases;
    cycles.push_back(last->json);
  }
} // namespace meshtie
