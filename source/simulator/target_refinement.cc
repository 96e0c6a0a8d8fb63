#include "target_refinement.h"

#include <deal.II/base/mpi.h>

#include <meshtie/base/format.h>

#include <boost/serialization/string.hpp>
#include <boost/serialization/vector.hpp>

#include <algorithm>
#include <array>
#include <cmath>

namespace meshtie
{
  namespace
  {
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


    /**
     * The factor from cell to cell of the geometric mesh toward a singular
     * face: 0.2, as hp-FEM grades toward singular edges and corners (sigma
     * 0.15-0.2 is the optimum of the geometric meshes of Babuska and Guo; the
     * hand-tuned meshes of doc/split-cantilever.txt grade the clamped edges by
     * 0.14-0.22). Measured on the split cantilever's target run (its step 5,
     * 18831 DoFs, p = 4 | 3): true error of the tip deflection 6.94e-5 /
     * 2.30e-5 / 1.31e-5 with factors 0.5 / 0.3 / 0.2; and at p = 4 on the
     * left box 8 x 6 x 6 graded 0.47 along x, its clamped edges by 0.5 /
     * 0.2 across: 1.82e-5 / 4.57e-6 at 90486 DoFs.
     */
    constexpr double grading_factor = 0.2;

    /**
     * Where a box body's singular marked error lies at its faces (a face
     * whose cells hold three quarters of it, or both faces of an axis a
     * quarter each and three quarters together), the 'Grading' that makes
     * the box a geometric mesh toward them: its cells' sizes falling by
     * grading_factor from cell to cell toward the faces, if that grades the
     * box more than it is. It adds no
     * DoFs. A box graded that far already gets one more layer of cells
     * toward those faces instead (its subdivisions raised by one per face, by
     * two where both faces of an axis qualify, graded anew by the factor;
     * @p may_subdivide: not once its cells were split, whose ids the new
     * numbering would lose). Returns the new 'Grading', the history's words
     * and the new subdivisions ({0, 0, 0}: unchanged), or empty words where no
     * face qualifies. The same on every rank (the shares are summed over all).
     */
    struct BoxRefinement
    {
      std::string                 grading, words;
      std::array<unsigned int, 3> subdivisions{{0, 0, 0}};
    };

    BoxRefinement
    grade_toward_singular_faces(
      const Body                          &body,
      const std::map<std::string, double> &singular_e2,
      const bool                           may_subdivide,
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
                const double to = std::pow(grading_factor, double(k) - 1);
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
      if (!toward.empty())
        return {MeshParameters::box_grading_text(ratio),
                body.parameters.name + ": graded toward " + toward +
                  ", each cell " + num(grading_factor) +
                  " x the next toward the face",
                {{0, 0, 0}}};
      // graded that far already: one more layer of cells toward each of
      // those faces, graded by the factor from cell to cell (the
      // geometric mesh of hp-FEM adds a layer toward the singularity at
      // every step); the cells are numbered anew, so not after a split
      if (!may_subdivide)
        return {};
      std::array<unsigned int, 3> n = m.subdivisions;
      for (unsigned int d = 0; d < 3; ++d)
        {
          const unsigned int sides =
            (at[2 * d] ? 1 : 0) + (at[2 * d + 1] ? 1 : 0);
          if (sides == 0)
            continue;
          // both faces of an axis: one layer at each, graded over each half
          n[d]            = m.subdivisions[d] + sides;
          const bool both = (at[2 * d] || ratio[2 * d] > 0) &&
                            (at[2 * d + 1] || ratio[2 * d + 1] > 0);
          if (both && n[d] % 2 == 1)
            n[d] += 1;
          for (unsigned int side = 0; side < 2; ++side)
            if (at[2 * d + side] || ratio[2 * d + side] > 0)
              {
                const unsigned int k =
                  both ? (side == 0 ? (n[d] + 1) / 2 : n[d] / 2) : n[d];
                ratio[2 * d + side] = std::pow(grading_factor, double(k) - 1);
              }
          toward += (toward.empty() ? "" : ", ") + std::string("axis ") +
                    "xyz"[d] + " " + std::to_string(m.subdivisions[d]) +
                    " -> " + std::to_string(n[d]) + " cells";
        }
      if (toward.empty())
        return {};
      return {MeshParameters::box_grading_text(ratio),
              body.parameters.name +
                ": a layer of cells more toward its singular faces (" + toward +
                "), graded by " + num(grading_factor) +
                " from cell to cell toward them",
              n};
    }
  } // namespace

  std::vector<CellIndicators>
  gather_indicators(const std::vector<std::unique_ptr<Body>> &bodies,
                    const std::vector<Vector<float>>         &error_indicator,
                    const MPI_Comm                            comm)
  {
    std::vector<CellIndicators> cells(bodies.size());
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        CellIndicators mine;
        for (const auto &cell :
             bodies[b]->triangulation->active_cell_iterators())
          if (cell->is_locally_owned())
            {
              mine.ids.push_back(cell->id().to_string());
              mine.eta.push_back(error_indicator[b][cell->active_cell_index()]);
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

    return cells;
  }

  TargetRefinement::TargetRefinement(const TargetAccuracyParameters &tp,
                                     const unsigned int              n_bodies,
                                     const MPI_Comm                  comm)
    : degree_increase(n_bodies, 0)
    , adaptive(n_bodies)
    , grading(n_bodies)
    , subdivisions(n_bodies, std::array<unsigned int, 3>{{0, 0, 0}})
    , tp(tp)
    , comm(comm)
    , last_action(n_bodies, Action::none)
    , all_cells_singular(n_bodies, false)
  {}

  void
  TargetRefinement::classify(const std::vector<std::unique_ptr<Body>> &bodies,
                             const std::vector<CellIndicators>        &cells)
  {
    // ---- singular or smooth, where the last step measured it: after a
    // p-step a cell whose indicator fell by less than 'rho_p' is
    // singular; after an h-step a child that keeps more than twice the
    // share 2^-p of a smooth error (of its parent's, spread evenly) is
    std::map<std::string, float> eta_now;
    for (unsigned int b = 0; b < cells.size(); ++b)
      {
        const unsigned int p          = bodies[b]->fe.degree;
        unsigned int       n_measured = 0, n_singular = 0;
        for (unsigned int i = 0; i < cells[b].ids.size(); ++i)
          {
            const std::string key = std::to_string(b) + ":" + cells[b].ids[i];
            eta_now[key]          = cells[b].eta[i];
            if (last_action[b] == Action::p)
              {
                const auto it = eta_before.find(key);
                if (it != eta_before.end() && it->second > 0)
                  {
                    singular[key] = cells[b].eta[i] > 0.6 * it->second;
                    ++n_measured;
                    n_singular += singular[key] ? 1 : 0;
                  }
              }
            else if (last_action[b] == Action::h && eta_before.count(key) == 0)
              {
                const auto it = eta_before.find(std::to_string(b) + ":" +
                                                parent_id(cells[b].ids[i]));
                if (it != eta_before.end() && it->second > 0)
                  singular[key] =
                    cells[b].eta[i] >
                    2 * std::pow(2., -double(p)) * it->second / std::sqrt(8.);
              }
          }
        if (last_action[b] == Action::p)
          all_cells_singular[b] = n_measured >= 2 && n_singular == n_measured;
        else if (last_action[b] != Action::none)
          all_cells_singular[b] = false;
      }
    eta_before.swap(eta_now);
  }

  bool
  TargetRefinement::is_singular(const unsigned int b, std::string id) const
  {
    for (; !id.empty(); id = parent_id(id))
      {
        const auto it = singular.find(std::to_string(b) + ":" + id);
        if (it != singular.end())
          return it->second;
      }
    return false;
  }

  std::vector<std::vector<unsigned int>>
  TargetRefinement::mark(const std::vector<CellIndicators> &cells) const
  {
    // ---- Doerfler marking over the assembly
    std::vector<std::pair<float, std::pair<unsigned int, unsigned int>>> all;
    double total = 0;
    for (unsigned int b = 0; b < cells.size(); ++b)
      for (unsigned int i = 0; i < cells[b].eta.size(); ++i)
        {
          all.push_back({cells[b].eta[i], {b, i}});
          total += double(cells[b].eta[i]) * cells[b].eta[i];
        }
    std::stable_sort(all.begin(), all.end(), [](const auto &a, const auto &b) {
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
    std::vector<std::vector<unsigned int>> marked(cells.size());
    for (const auto &c : all)
      if (c.first >= (1 - 1e-4) * cut && c.first > 0)
        marked[c.second.first].push_back(c.second.second);

    return marked;
  }

  std::string
  TargetRefinement::refine_body(const unsigned int               b,
                                const Body                      &body,
                                const CellIndicators            &cells,
                                const std::vector<unsigned int> &marked,
                                Action                          &choice,
                                double                          &predicted)
  {
    const unsigned int            p          = body.fe.degree;
    const double                  dofs_b     = body.dof_handler.n_dofs();
    double                        e_singular = 0, e_smooth = 0;
    std::vector<std::string>      singular_cells, all_cells;
    std::map<std::string, double> singular_e2;
    for (const unsigned int i : marked)
      {
        const double e2 = double(cells.eta[i]) * cells.eta[i];
        all_cells.push_back(cells.ids[i]);
        if (is_singular(b, cells.ids[i]))
          {
            e_singular += e2;
            singular_cells.push_back(cells.ids[i]);
            singular_e2[cells.ids[i]] = e2;
          }
        else
          e_smooth += e2;
      }
    const bool can_raise = p < 7;
    choice               = Action::p;
    std::string why;
    if (tp.refinement == TargetAccuracyParameters::Refinement::h)
      choice = Action::h;
    else if (tp.refinement == TargetAccuracyParameters::Refinement::p)
      choice = can_raise ? Action::p : Action::h;
    else if (e_singular > e_smooth || !can_raise)
      {
        choice = Action::h;
        why    = can_raise ? percent(e_singular / (e_singular + e_smooth)) +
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
        tp.refinement == TargetAccuracyParameters::Refinement::automatic &&
        e_singular > 0 &&
        body.parameters.mesh.source == MeshParameters::Source::box)
      {
        const auto graded = grade_toward_singular_faces(body,
                                                        singular_e2,
                                                        adaptive[b].empty(),
                                                        comm);
        if (!graded.words.empty())
          {
            choice     = Action::grade;
            grading[b] = graded.grading;
            what       = graded.words;
            if (graded.subdivisions[0] > 0)
              {
                subdivisions[b]    = graded.subdivisions;
                const auto  &old_n = body.parameters.mesh.subdivisions;
                const double grow  = double(graded.subdivisions[0]) *
                                    graded.subdivisions[1] *
                                    graded.subdivisions[2] /
                                    (double(old_n[0]) * old_n[1] * old_n[2]);
                predicted += dofs_b * (grow - 1);
                // the cells are numbered anew: what was learnt of them goes
                forget_cells(b);
              }
          }
      }
    if (choice == Action::grade)
      ;
    else if (choice == Action::p)
      {
        degree_increase[b] += 1;
        predicted += dofs_b * (std::pow((p + 2.) / (p + 1.), 3) - 1);
        what = body.parameters.name + ": p " + std::to_string(p) + " -> " +
               std::to_string(p + 1);
      }
    else
      {
        const auto &chosen =
          (tp.refinement == TargetAccuracyParameters::Refinement::automatic &&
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
               std::to_string(cells.ids.size()) + " cells";
        adaptive[b].push_back(std::move(s));
      }
    return what + (why.empty() ? "" : " (" + why + ")");
  }

  void
  TargetRefinement::forget_cells(const unsigned int b)
  {
    const std::string prefix = std::to_string(b) + ":";
    for (auto it = singular.begin(); it != singular.end();)
      if (it->first.compare(0, prefix.size(), prefix) == 0)
        it = singular.erase(it);
      else
        ++it;
    all_cells_singular[b] = false;
  }

  int
  TargetRefinement::joint_partner(
    const std::vector<std::unique_ptr<Body>>     &bodies,
    const std::vector<std::vector<unsigned int>> &tied_to,
    const unsigned int                            b) const
  {
    if (tp.refinement != TargetAccuracyParameters::Refinement::automatic ||
        !all_cells_singular[b] || b >= tied_to.size())
      return -1;
    int partner = -1;
    for (const unsigned int q : tied_to[b])
      if (bodies[q]->fe.degree < bodies[b]->fe.degree &&
          bodies[q]->fe.degree < 7 &&
          (partner < 0 || bodies[q]->fe.degree < bodies[partner]->fe.degree))
        partner = q;
    return partner;
  }

  std::string
  TargetRefinement::refine(
    const std::vector<std::unique_ptr<Body>>     &bodies,
    const std::vector<CellIndicators>            &cells,
    const std::vector<std::vector<unsigned int>> &tied_to,
    double                                       &predicted)
  {
    classify(bodies, cells);
    const auto          marked = mark(cells);
    std::string         action;
    std::vector<Action> now(cells.size(), Action::none);
    predicted = 0;
    for (unsigned int b = 0; b < cells.size(); ++b)
      predicted += bodies[b]->dof_handler.n_dofs();
    for (unsigned int b = 0; b < cells.size(); ++b)
      {
        if (marked[b].empty() || now[b] == Action::p)
          continue;
        const int   partner = joint_partner(bodies, tied_to, b);
        std::string words;
        if (partner >= 0)
          {
            // (the partner may have been marked and raised already)
            const Body &q = *bodies[partner];
            if (now[partner] != Action::p)
              {
                degree_increase[partner] += 1;
                predicted +=
                  q.dof_handler.n_dofs() *
                  (std::pow((q.fe.degree + 2.) / (q.fe.degree + 1.), 3) - 1);
                now[partner] = Action::p;
              }
            now[b] = Action::none;
            // what b's cells showed was the joint's limit, not theirs: they
            // count as not measured again
            forget_cells(b);
            words = q.parameters.name + ": p " + std::to_string(q.fe.degree) +
                    " -> " + std::to_string(q.fe.degree + 1) +
                    " (the error of " + bodies[b]->parameters.name +
                    " is held at its joint with it: every cell of " +
                    bodies[b]->parameters.name +
                    " kept its error when its order rose)";
          }
        else
          words =
            refine_body(b, *bodies[b], cells[b], marked[b], now[b], predicted);
        action += (action.empty() ? "" : "; ") + words;
      }
    last_action = now;
    return action;
  }
} // namespace meshtie
