#include <deal.II/base/mpi.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/output/tie_report.h>
#include <meshtie/system/rigid_modes.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace meshtie
{
  namespace
  {
    /**
     * Per pair, the count, first and second moments of the tied slave nodes
     * (n, sum x, sum x_i x_j for i <= j), about the slave body's centre so
     * that they lose nothing to where the scene sits: one pass, one
     * reduction.
     */
    std::vector<double>
    tied_node_moments(const ElasticSystem &system, const Ties &ties)
    {
      std::vector<double> moments(10 * ties.pairs.size(), 0.);
      for (const auto &node : ties.nodes)
        if (node.tied && !node.edge_only)
          {
            const unsigned int pi = ties.pair_index(node.body, node.master);
            const Tensor<1, 3> x =
              node.position - system.bodies[node.body]->bounding_box.center();
            double *m = &moments[10 * pi];
            m[0] += 1;
            for (unsigned int i = 0, k = 4; i < 3; ++i)
              {
                m[1 + i] += x[i];
                for (unsigned int j = i; j < 3; ++j, ++k)
                  m[k] += x[i] * x[j];
              }
          }
      Utilities::MPI::sum(moments, system.comm, moments);
      return moments;
    }

    /** The pair's line: counts, why this side is slave, dropped DoFs, gap
     * and overlap (below 1e-12 of @p lscale: round-off); a coarse slave. */
    void
    print_pair_line(ConditionalOStream      &pcout,
                    const ElasticSystem     &system,
                    const TiePairStatistics &tp,
                    const std::string       &pair_name,
                    const double             lscale)
    {
      const auto &bodies = system.bodies;
      pcout << "Tie " << pair_name << " (slave:master): " << tp.tied << " of "
            << tp.contact_nodes << " contact nodes tied";
      if (tp.untied > 0)
        pcout << ", " << tp.untied << " untied";
      if (tp.edge_only > 0)
        pcout
          << ", " << tp.edge_only
          << " meet the master along an edge or at a point only (no area to tie)";
      if (tp.reversed)
        pcout
          << " (the denser side is master here: the other orientation would "
             "close a cycle of ties)";
      if (tp.by_coverage)
        pcout << " (the slave although " << bodies[tp.master]->parameters.name
              << " is as dense or denser: its faces are wider than the joint, "
              << num(tp.master_area_on_slave, 3) << " of their area lies on "
              << bodies[tp.slave]->parameters.name << ", "
              << num(tp.slave_area_on_master, 3) << " of "
              << bodies[tp.slave]->parameters.name << "'s on it)";
      if (tp.dropped_constrained > 0)
        pcout << ", " << tp.dropped_constrained
              << " slave DoFs kept their Dirichlet condition";
      if (tp.dropped_hanging > 0)
        pcout
          << ", " << tp.dropped_hanging
          << " slave DoFs are hanging nodes (interpolated from their coarse face)";
      pcout << ", max gap "
            << num(tp.max_gap < 1e-12 * lscale ? 0. : tp.max_gap, 3)
            << ", max overlap "
            << num(tp.max_overlap < 1e-12 * lscale ? 0. : tp.max_overlap, 3)
            << '\n';
      if (tp.master_density > 2 * tp.slave_density)
        pcout
          << "Warning: tie " << pair_name
          << ": the slave is coarser than its master ("
          << num(tp.master_density / tp.slave_density, 3)
          << " times fewer face DoFs per length)"
          << (tp.mortar ?
                "; mortar ties stay consistent, but the finer side as slave is more "
                "accurate.\n" :
                "; node-to-face ties with a coarser slave do not converge. Let the "
                "denser body be the slave, or use 'Tie method = mortar'.\n");
    }

    /**
     * The spread of the tied nodes of pair @p tp (their moments @p m): on one
     * line (or at one point) the joint holds no rotation about that line,
     * and if nothing else holds the body the system is singular.
     */
    void
    check_tied_spread(ConditionalOStream      &pcout,
                      const ElasticSystem     &system,
                      const Ties              &ties,
                      const TiePairStatistics &tp,
                      const std::string       &pair_name,
                      const double            *m,
                      const bool               statics)
    {
      const auto    &bodies = system.bodies;
      const double   n      = m[0];
      const Point<3> origin = bodies[tp.slave]->bounding_box.center();
      // other joints or supports of the slave body hold what this one does
      // not: then a line of tied nodes is no mechanism
      bool held_otherwise = false;
      for (const auto &other : ties.pairs)
        if (&other != &tp && other.tied > 0 &&
            (other.slave == tp.slave || other.master == tp.slave))
          held_otherwise = true;
      for (const auto &bc : bodies[tp.slave]->parameters.boundary_conditions)
        if (bc.type != BoundaryConditionParameters::Type::traction &&
            bc.type != BoundaryConditionParameters::Type::force &&
            bc.type != BoundaryConditionParameters::Type::pressure)
          held_otherwise = true;
      if (!(n > 0) || held_otherwise)
        return;
      const Tensor<1, 3>    mean({m[1] / n, m[2] / n, m[3] / n});
      SymmetricTensor<2, 3> cov;
      for (unsigned int i = 0, k = 4; i < 3; ++i)
        for (unsigned int j = i; j < 3; ++j, ++k)
          cov[i][j] = m[k] / n - mean[i] * mean[j];
      const auto ev = eigenvalues(cov); // descending
      if (ev[1] > 1e-10 * std::max(ev[0], 1e-300) && n >= 3)
        return;
      std::ostringstream o;
      o << "tie " << pair_name << ": its " << n
        << " tied slave nodes lie on one line (around " << vec(origin + mean)
        << "): the joint holds no rotation about it, and nothing else holds body "
        << bodies[tp.slave]->parameters.name
        << ", so the stiffness matrix is singular. Refine the slave mesh across "
           "the contact region (it is narrower than its cells), or support the "
           "body.";
      // a static solve would return one of infinitely many answers
      if (statics)
        throw ComputationError(o.str());
      pcout << "Warning: " << o.str()
            << " Expect an extra zero-frequency mode.\n";
    }

    /** The untied slave nodes of pair @p tp: up to five of them, from all
     * ranks. */
    void
    print_untied_nodes(ConditionalOStream      &pcout,
                       const ElasticSystem     &system,
                       const Ties              &ties,
                       const TiePairStatistics &tp)
    {
      const auto           &bodies = system.bodies;
      std::vector<Point<3>> mine;
      for (const auto &node : ties.nodes)
        if (!node.tied && !node.edge_only && node.body == tp.slave &&
            mine.size() < 5)
          mine.push_back(node.position);
      std::vector<Point<3>> some;
      for (const auto &list : Utilities::MPI::all_gather(system.comm, mine))
        for (const auto &x : list)
          if (some.size() < 5)
            some.push_back(x);
      pcout
        << "Warning: " << tp.untied << " slave nodes of body "
        << bodies[tp.slave]->parameters.name << " lie near body "
        << bodies[tp.master]->parameters.name
        << " but found no master face within the tolerances (nearest inside projection "
        << num(tp.max_untied_distance, 3) << " away); they are not tied";
      if (tp.unconverged > 0)
        pcout
          << " (" << tp.unconverged
          << " of them because the closest-point projection on a nearby master "
             "face did not converge: please report this scene)";
      pcout << ". At:";
      for (const auto &x : some)
        pcout << " (" << vec(x) << ")";
      pcout << (tp.untied > some.size() ? " ...\n" : "\n");
    }

    /** The pair's entry in summary.json. */
    Json
    pair_json(const ElasticSystem &system, const TiePairStatistics &tp)
    {
      const auto &bodies = system.bodies;
      Json        j;
      j["slave"]                       = bodies[tp.slave]->parameters.name;
      j["master"]                      = bodies[tp.master]->parameters.name;
      j["slave_face_density"]          = tp.slave_density;
      j["master_face_density"]         = tp.master_density;
      j["contact_nodes"]               = tp.contact_nodes;
      j["tied_nodes"]                  = tp.tied;
      j["untied_nodes"]                = tp.untied;
      j["edge_contact_nodes"]          = tp.edge_only;
      j["unconverged_projections"]     = tp.unconverged;
      j["dropped_dofs_with_dirichlet"] = tp.dropped_constrained;
      j["hanging_slave_dofs"]          = tp.dropped_hanging;
      j["max_gap"]                     = tp.max_gap;
      j["max_overlap"]                 = tp.max_overlap;
      j["reversed_to_avoid_cycle"]     = tp.reversed;
      j["slave_by_coverage"]           = tp.by_coverage;
      j["slave_area_on_master"]        = tp.slave_area_on_master;
      j["master_area_on_slave"]        = tp.master_area_on_slave;
      j["method"]                      = tp.mortar ? "mortar" : "node-to-face";
      if (tp.mortar)
        {
          j["mortar_slave_faces"]  = tp.mortar_faces;
          j["mortar_covered_area"] = tp.mortar_area;
        }
      return j;
    }

    /** 'Pair tie methods' that name two bodies not tied to each other. */
    void
    check_pair_methods(ConditionalOStream      &pcout,
                       const ElasticSystem     &system,
                       const Ties              &ties,
                       const ContactParameters &contact)
    {
      const auto &bodies = system.bodies;
      for (const auto &pm : contact.pair_methods)
        {
          bool tied = false;
          for (const auto &tp : ties.pairs)
            tied = tied || (tp.tied > 0 &&
                            std::minmax(bodies[tp.slave]->parameters.name,
                                        bodies[tp.master]->parameters.name) ==
                              std::minmax(pm.first.first, pm.first.second));
          if (!tied)
            pcout
              << "Warning: subsection Contact, entry 'Pair tie methods' sets the method of "
              << pm.first.first << ":" << pm.first.second
              << ", but these two bodies are not tied to each other; the entry has no "
                 "effect.\n";
        }
    }

    /** What the mortar rules left out or could not make exact. */
    void
    mortar_warnings(ConditionalOStream &pcout, const Ties &ties)
    {
      if (ties.mortar_weak_nodes + ties.mortar_dropped_segments +
            ties.mortar_unstable >
          0)
        pcout
          << "Warning: mortar ties: " << ties.mortar_weak_nodes
          << " slave DoFs of tied nodes left free (their faces are covered by less than "
             "1 % of their shape function's integral, or not at all), "
          << ties.mortar_dropped_segments
          << " overlap segments dropped (a point farther from its master face than "
             "three gap tolerances, or a projection that did not converge), "
          << ties.mortar_unstable
          << " tied nodes left out of a face's equations (a sliver of coverage made "
             "their dual function ill-conditioned; they keep their other faces' ties). "
             "The ties stay consistent; check the contact region if these are many.\n";
      if (ties.mortar_hanging_unshared > 0)
        pcout
          << "Warning: mortar ties: " << ties.mortar_hanging_unshared
          << " hanging slave DoFs on faces with no other free tied DoF to take their "
             "share of the interface traction (a face at the border of the contact "
             "area, or clamped around): the ties there are not exact for a constant "
             "traction. Refine the slave's cells at the tied face alike, or make the "
             "refined body the master ('Tie pairs', 'Slave side').\n";
    }

    /** The mortar integration on curved faces and its estimated error. */
    Json
    mortar_integration(ConditionalOStream      &pcout,
                       const Ties              &ties,
                       const ContactParameters &contact)
    {
      // the error of the segment integration falls like n^-4 in the pieces
      // per master edge (measured): the change from n / 2 to n is about
      // 15 times the error at n
      const double estimate = ties.mortar_integration_change / 15;
      pcout << "Mortar integration: " << ties.mortar_curved_faces
            << " slave faces curved or distorted, " << ties.mortar_pieces
            << " pieces per master edge; tie coefficients change by at most "
            << num_or_below(ties.mortar_integration_change, 1e-10, 2)
            << " from " << ties.mortar_pieces / 2
            << " pieces (integration error about "
            << num_or_below(estimate, 1e-10, 2) << ")\n";
      if (estimate > contact.mortar_integration_tolerance)
        pcout
          << "Warning: the estimated error of the mortar integration on curved faces, "
          << num(estimate, 2) << ", is above 'Mortar integration tolerance' ("
          << num(contact.mortar_integration_tolerance, 2)
          << "); raise 'Mortar edge subdivisions' in subsection Contact (the error "
             "falls like n^-4) or refine the contact faces.\n";
      Json m;
      m["curved_slave_faces"] = ties.mortar_curved_faces;
      m["pieces_per_edge"]    = ties.mortar_pieces;
      m["coefficient_change"] = ties.mortar_integration_change;
      m["estimated_error"]    = estimate;
      return m;
    }
  } // namespace

  TieReport
  report_tie_pairs(ConditionalOStream      &pcout,
                   const ElasticSystem     &system,
                   const Ties              &ties,
                   const ContactParameters &contact,
                   const bool               statics)
  {
    const auto               &bodies  = system.bodies;
    const std::vector<double> moments = tied_node_moments(system, ties);
    // gaps below 1e-12 of the assembly size are round-off
    const double lscale = 2 * assembly_extent(system).second;
    TieReport    report;
    unsigned int no_contact = 0;
    for (const auto &tp : ties.pairs)
      {
        const std::string pair_name = bodies[tp.slave]->parameters.name + ":" +
                                      bodies[tp.master]->parameters.name;
        // bodies whose boxes are near but whose faces never meet: one line
        // for all of them (listed pairs are always reported)
        if (!tp.requested && tp.contact_nodes == 0)
          {
            ++no_contact;
            continue;
          }
        print_pair_line(pcout, system, tp, pair_name, lscale);
        check_tied_spread(pcout,
                          system,
                          ties,
                          tp,
                          pair_name,
                          &moments[10 * (&tp - ties.pairs.data())],
                          statics);
        if (tp.mortar && tp.mortar_faces > 0)
          pcout << "Tie " << pair_name
                << " mortar integration: " << tp.mortar_faces
                << " slave faces, covered area " << num(tp.mortar_area, 6)
                << '\n';
        if (tp.untied > 0)
          print_untied_nodes(pcout, system, ties, tp);
        report.pairs.push_back(pair_json(system, tp));
      }
    if (no_contact > 0)
      pcout
        << "Tie search: " << no_contact << " more pair"
        << (no_contact > 1 ? "s" : "")
        << " of nearby bodies with no contact nodes (bounding boxes close, no faces "
           "within the tolerances)\n";
    check_pair_methods(pcout, system, ties, contact);
    mortar_warnings(pcout, ties);
    if (ties.mortar_curved_faces > 0)
      {
        report.has_mortar_integration = true;
        report.mortar_integration = mortar_integration(pcout, ties, contact);
      }
    return report;
  }
} // namespace meshtie
