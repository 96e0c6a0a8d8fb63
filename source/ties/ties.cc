#include <deal.II/base/mpi.h>
#include <deal.II/base/mpi.templates.h>

#include <deal.II/fe/fe_values.h>

#include <deal.II/lac/la_parallel_vector.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/ties/mortar.h>
#include <meshtie/ties/ties.h>

#include <array>
#include <cmath>
#include <functional>
#include <iomanip>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

#include "bounding_boxes.h"

namespace meshtie
{
  Ties::Ties(const std::vector<std::unique_ptr<Body>> &bodies_,
             const GlobalDoFMap                       &dof_map_,
             const ContactParameters                  &parameters_,
             const MPI_Comm                            comm_)
    : bodies(bodies_)
    , dof_map(dof_map_)
    , parameters(parameters_)
    , comm(comm_)
  {}

  bool
  Ties::on_surface(const unsigned int body, const types::boundary_id id) const
  {
    const auto it = parameters.surfaces.find(bodies[body]->parameters.name);
    return it == parameters.surfaces.end() ||
           std::find(it->second.begin(), it->second.end(), id) !=
             it->second.end();
  }

  double
  Ties::gap_length(const double face_diameter) const
  {
    return parameters.absolute_tolerances ?
             parameters.gap_tolerance :
             parameters.gap_tolerance * face_diameter;
  }

  void
  Ties::build(
    const std::function<bool(types::global_dof_index)> &is_constrained,
    const std::function<const HangingLine *(types::global_dof_index)> &hanging)
  {
    hanging_line = hanging ?
                     hanging :
                     [](const types::global_dof_index) -> const HangingLine * {
      return nullptr;
    };
    lines.clear();
    nodes.clear();
    surface = MasterSurface();
    select_pairs();
    if (pairs.empty())
      return;
    collect_master_faces();

    const NodeToFaceRule rule(parameters.rigid_correction);
    bool                 mortar = false;
    for (const auto &p : pairs)
      mortar = mortar || p.mortar;
    std::map<types::global_dof_index, MortarRow> mortar_rows;
    for (unsigned int s = 0; s < bodies.size(); ++s)
      {
        std::vector<unsigned int> pair_ids;
        for (unsigned int i = 0; i < pairs.size(); ++i)
          if (pairs[i].slave == s)
            pair_ids.push_back(i);
        if (pair_ids.empty())
          continue;
        for (const auto &entry : slave_boundary_nodes(s))
          tie_node(s, entry.second, pair_ids, rule, is_constrained);
        std::vector<unsigned int> mortar_pairs;
        for (const unsigned int pi : pair_ids)
          if (pairs[pi].mortar)
            mortar_pairs.push_back(pi);
        if (!mortar_pairs.empty())
          build_mortar_rows(s, mortar_pairs, is_constrained, mortar_rows);
      }
    if (mortar)
      finish_mortar_lines(mortar_rows, is_constrained);
    reduce_pair_statistics();
  }

  void
  Ties::collect_master_faces()
  {
    // the master faces near this rank's slave faces (of its owned cells and
    // with its owned nodes: the faces it integrates and the nodes it ties),
    // not the whole master surface: each rank's region of every master, then
    // the faces sent where they are needed
    for (unsigned int m = 0; m < bodies.size(); ++m)
      {
        bool       any = false;
        RankRegion mine;
        for (const auto &p : pairs)
          if (p.master == m)
            {
              any                = true;
              const Body  &slave = *bodies[p.slave];
              const double margin =
                3 * gap_length(max_face_diameter[m]) + 1e-12;
              std::vector<types::global_dof_index> face_dofs(
                slave.fe.n_dofs_per_face());
              for (const auto &cell : slave.dof_handler.active_cell_iterators())
                if (!cell->is_artificial() && cell->at_boundary())
                  for (const auto f : cell->face_indices())
                    if (cell->face(f)->at_boundary() &&
                        on_surface(p.slave, cell->face(f)->boundary_id()))
                      {
                        // the faces it integrates (owned cells) and those
                        // with nodes it ties (a shared mesh's cells are all
                        // there: not every one is this rank's)
                        if (!cell->is_locally_owned())
                          {
                            cell->face(f)->get_dof_indices(face_dofs);
                            bool owns = false;
                            for (const auto i : face_dofs)
                              owns =
                                owns || slave.locally_owned_dofs.is_element(i);
                            if (!owns)
                              continue;
                          }
                        // a curved face bulges beyond its vertices' box
                        BoundingBox<3> box = cell->face(f)->bounding_box();
                        box.extend(0.25 * cell->face(f)->diameter() + margin);
                        if (mine.empty)
                          mine.box = box;
                        else
                          mine.box.merge_with(box);
                        mine.empty = false;
                      }
            }
        if (any)
          surface.add_faces(
            *bodies[m],
            dof_map,
            all_gather_regions(mine, comm),
            [this, m](const types::boundary_id id) {
              return on_surface(m, id);
            },
            comm);
      }
    surface.build_index();
  }

  std::map<types::global_dof_index, Ties::BoundaryNode>
  Ties::slave_boundary_nodes(const unsigned int s) const
  {
    // outward normals of all boundary faces at their nodes, per node (key:
    // global index of the x component of a node; at edges and corners a node
    // has several boundary faces: the normal criterion holds if it holds for
    // one of them)
    const Body        &body = *bodies[s];
    const unsigned int ns   = body.scalar_fe.n_dofs_per_cell();
    std::map<types::global_dof_index, BoundaryNode> result;
    FEValues<3>                                     fv(body.mapping(),
                   body.scalar_fe,
                   Quadrature<3>(body.scalar_fe.get_unit_support_points()),
                   update_quadrature_points | update_inverse_jacobians);
    std::vector<types::global_dof_index> indices(body.fe.n_dofs_per_cell());
    for (const auto &cell : body.dof_handler.active_cell_iterators())
      if (!cell->is_artificial() && cell->at_boundary())
        {
          bool evaluated = false;
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary() &&
                on_surface(s, cell->face(f)->boundary_id()))
              {
                if (!evaluated)
                  {
                    fv.reinit(typename Triangulation<3>::cell_iterator(cell));
                    cell->get_dof_indices(indices);
                    evaluated = true;
                  }
                Tensor<1, 3> nref;
                nref[f / 2] = (f % 2 == 0 ? -1. : 1.);
                for (unsigned int k = 0; k < ns; ++k)
                  if (body.scalar_fe.has_support_on_face(k, f))
                    {
                      const auto local =
                        indices[body.fe.component_to_system_index(0, k)];
                      if (!body.locally_owned_dofs.is_element(local))
                        continue;
                      Tensor<1, 3> n =
                        transpose(Tensor<2, 3>(fv.inverse_jacobian(k))) * nref;
                      n /= n.norm();
                      BoundaryNode &nd = result[dof_map.to_global(s, local)];
                      nd.normals.push_back(n);
                      nd.position = fv.quadrature_point(k);
                      for (unsigned int c = 0; c < 3; ++c)
                        nd.dofs[c] = dof_map.to_global(
                          s, indices[body.fe.component_to_system_index(c, k)]);
                    }
              }
        }
    return result;
  }

  Ties::MasterSearch
  Ties::search_master(const BoundaryNode              &bn,
                      const std::vector<unsigned int> &pair_ids,
                      SlaveNode                       &node) const
  {
    const Point<3> &x = bn.position;
    const double    cos_angle =
      std::cos(parameters.normal_angle * numbers::PI / 180.);
    MasterSearch found;
    double       best_distance = std::numeric_limits<double>::max();
    for (const unsigned int pi : pair_ids)
      {
        const unsigned int m = pairs[pi].master;
        const double       g = gap_length(max_face_diameter[m]);
        // search three tolerances wide, to report untied nodes near a
        // contact
        if (!inflated(bodies[m]->bounding_box, 3 * g + 1e-12).point_inside(x))
          continue;
        for (const unsigned int fi : surface.candidates(x, 3 * g + 1e-12, m))
          {
            const MasterFace &face = surface.faces[fi];
            const double      gf   = gap_length(face.diameter);
            if (x.distance(face.center) >
                (parameters.absolute_tolerances ?
                   parameters.search_distance :
                   parameters.search_distance * face.diameter) +
                  gf)
              continue;
            if (!surface.may_project(fi,
                                     x,
                                     3 * gf + 1e-12 * face.diameter,
                                     parameters.inside_tolerance))
              continue;
            const Projection proj =
              surface.project(face, x, parameters.inside_tolerance);
            if (!proj.inside)
              continue;
            if (!proj.converged)
              {
                // never dropped unseen: a node near a face whose projection
                // failed is a contact node, reported untied
                if (proj.distance <= 3 * gf + 1e-12 * face.diameter)
                  {
                    found.near        = true;
                    found.unconverged = true;
                    found.nearest     = std::min(found.nearest, proj.distance);
                  }
                continue;
              }
            bool facing = false;
            for (const auto &n_s : bn.normals)
              facing = facing || (proj.normal * n_s <= -cos_angle);
            // a contact node: it faces a master face and projects inside it
            // not much farther than the gap tolerance
            if (!facing || proj.distance > 3 * gf + 1e-12 * face.diameter)
              continue;
            found.near    = true;
            found.nearest = std::min(found.nearest, proj.distance);
            if (proj.distance > gf + 1e-12 * face.diameter)
              continue;
            // a clearly closer face wins; of equally close faces the first
            // pair's (in the order of the pairs), and of one master (a node
            // over a master edge) the first face in mesh order (by cell id:
            // not the order the search finds them in, which follows the
            // coordinates, so that a moved or rotated scene would take the
            // other face's rotation W_m; nor the faces' order in the surface,
            // which follows the partition)
            const double tie_tolerance = 1e-12 * face.diameter;
            if (proj.distance < best_distance - tie_tolerance ||
                (node.tied && node.master == m &&
                 proj.distance <= best_distance + tie_tolerance &&
                 face.before(surface.faces[node.face])))
              {
                best_distance   = proj.distance;
                node.tied       = true;
                node.master     = m;
                node.face       = fi;
                node.projection = proj;
                node.signed_gap = (x - proj.point) * proj.normal;
                found.best_pair = pi;
              }
          }
      }
    return found;
  }

  void
  Ties::tie_node(
    const unsigned int                                  s,
    const BoundaryNode                                 &bn,
    const std::vector<unsigned int>                    &pair_ids,
    const NodeToFaceRule                               &rule,
    const std::function<bool(types::global_dof_index)> &is_constrained)
  {
    SlaveNode node;
    node.body                = s;
    node.position            = bn.position;
    node.dofs                = bn.dofs;
    const MasterSearch found = search_master(bn, pair_ids, node);
    if (!found.near)
      return;
    if (!node.tied)
      {
        TiePairStatistics &st = pairs[pair_ids[0]];
        st.contact_nodes += 1;
        st.untied += 1;
        st.unconverged += found.unconverged ? 1 : 0;
        if (found.nearest < std::numeric_limits<double>::max())
          st.max_untied_distance =
            std::max(st.max_untied_distance, found.nearest);
        nodes.push_back(node);
        return;
      }
    TiePairStatistics &st = pairs[found.best_pair];
    st.contact_nodes += 1;
    st.tied += 1;
    st.max_gap       = std::max(st.max_gap, node.signed_gap);
    st.max_overlap   = std::max(st.max_overlap, -node.signed_gap);
    const auto three = rule.lines(node.dofs,
                                  bn.position,
                                  surface.faces[node.face],
                                  node.projection);
    for (const auto &line : three)
      if (this->hanging(line.row))
        st.dropped_hanging += 1;
      else if (is_constrained(line.row))
        st.dropped_constrained += 1;
      else if (!st.mortar)
        lines.push_back(line);
    nodes.push_back(node);
  }

  void
  Ties::reduce_pair_statistics()
  {
    for (auto &st : pairs)
      {
        st.contact_nodes = Utilities::MPI::sum(st.contact_nodes, comm);
        st.tied          = Utilities::MPI::sum(st.tied, comm);
        st.untied        = Utilities::MPI::sum(st.untied, comm);
        st.edge_only     = Utilities::MPI::sum(st.edge_only, comm);
        st.unconverged   = Utilities::MPI::sum(st.unconverged, comm);
        st.dropped_constrained =
          Utilities::MPI::sum(st.dropped_constrained, comm);
        st.dropped_hanging = Utilities::MPI::sum(st.dropped_hanging, comm);
        st.max_gap         = Utilities::MPI::max(st.max_gap, comm);
        st.max_overlap     = Utilities::MPI::max(st.max_overlap, comm);
        st.max_untied_distance =
          Utilities::MPI::max(st.max_untied_distance, comm);
        MESHTIE_REQUIRE(!st.requested || st.tied > 0,
                        "Subsection Contact: the pair '" +
                          bodies[st.slave]->parameters.name + ":" +
                          bodies[st.master]->parameters.name +
                          "' is listed in 'Tie pairs' but no slave node of '" +
                          bodies[st.slave]->parameters.name +
                          "' found a master face within the tolerances. Check "
                          "that the surfaces meet, or raise 'Gap tolerance' or "
                          "'Normal angle'.");
      }
  }

  bool
  Ties::is_slave(const unsigned int body) const
  {
    for (const auto &p : pairs)
      if (p.slave == body)
        return true;
    return false;
  }

  unsigned int
  Ties::pair_index(const unsigned int s, const unsigned int m) const
  {
    for (unsigned int i = 0; i < pairs.size(); ++i)
      if (pairs[i].slave == s && pairs[i].master == m)
        return i;
    return 0;
  }

  bool
  Ties::is_mortar(const SlaveNode &node) const
  {
    return !pairs.empty() && pairs[pair_index(node.body, node.master)].mortar;
  }

  std::vector<std::array<unsigned int, 4>>
  Ties::piece_links() const
  {
    std::set<std::array<unsigned int, 4>> mine;
    for (const auto &node : nodes)
      // a node on a master's edge only links nothing to that master
      if (node.tied && !node.edge_only)
        {
          const Body &b = *bodies[node.body];
          const auto  j = node.dofs[0] - dof_map.first_owned(node.body);
          const std::array<unsigned int, 4> link = {
            {node.body,
             b.piece_of_owned_dof[j],
             node.master,
             surface.faces[node.face].piece}};
          mine.insert(link);
        }
    std::set<std::array<unsigned int, 4>> all;
    for (const auto &list : Utilities::MPI::all_gather(
           comm,
           std::vector<std::array<unsigned int, 4>>(mine.begin(), mine.end())))
      all.insert(list.begin(), list.end());
    return {all.begin(), all.end()};
  }
} // namespace meshtie
