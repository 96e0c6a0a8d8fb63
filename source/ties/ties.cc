#include <deal.II/base/mpi.h>
#include <deal.II/fe/fe_values.h>

#include <deal.II/base/mpi.templates.h>
#include <deal.II/lac/la_parallel_vector.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/ties/mortar.h>
#include <meshtie/ties/ties.h>

#include <set>

#include <iomanip>
#include <sstream>

#include <cmath>
#include <map>
#include <numeric>

namespace meshtie
{
  Ties::Ties(const std::vector<std::unique_ptr<Body>> &bodies_,
             const GlobalDoFMap &                      dof_map_,
             const ContactParameters &                 parameters_,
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
           std::find(it->second.begin(), it->second.end(), id) != it->second.end();
  }

  double
  Ties::gap_length(const double face_diameter) const
  {
    return parameters.absolute_tolerances ? parameters.gap_tolerance :
                                            parameters.gap_tolerance * face_diameter;
  }

  namespace
  {
    BoundingBox<3>
    inflated(const BoundingBox<3> &box, const double amount)
    {
      BoundingBox<3> b = box;
      b.extend(amount);
      return b;
    }

    /** p / (mean diameter of the boundary faces of @p body inside @p region). */
    double
    face_density(const Body &body, const BoundingBox<3> &region, const MPI_Comm comm)
    {
      double sum = 0, count = 0;
      for (const auto &cell : body.triangulation->active_cell_iterators())
        if (cell->is_locally_owned() && cell->at_boundary())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary() &&
                boxes_overlap(cell->face(f)->bounding_box(), region))
              {
                sum += cell->face(f)->diameter();
                count += 1;
              }
      sum   = Utilities::MPI::sum(sum, comm);
      count = Utilities::MPI::sum(count, comm);
      return count > 0 ? body.parameters.fe_degree / (sum / count) : 0.;
    }
  } // namespace

  void
  Ties::select_pairs()
  {
    const unsigned int n = bodies.size();
    max_face_diameter.assign(n, 0.);
    for (unsigned int b = 0; b < n; ++b)
      {
        double d = 0;
        for (const auto &cell : bodies[b]->triangulation->active_cell_iterators())
          if (cell->is_locally_owned() && cell->at_boundary())
            for (const auto f : cell->face_indices())
              if (cell->face(f)->at_boundary())
                d = std::max(d, cell->face(f)->diameter());
        max_face_diameter[b] = Utilities::MPI::max(d, comm);
      }
    auto index_of = [&](const std::string &name) {
      for (unsigned int b = 0; b < n; ++b)
        if (bodies[b]->parameters.name == name)
          return b;
      return n;
    };
    auto is_excluded = [&](unsigned int a, unsigned int b) {
      for (const auto &e : parameters.excluded)
        {
          const unsigned int x = index_of(e.first), y = index_of(e.second);
          if ((x == a && y == b) || (x == b && y == a))
            return true;
        }
      return false;
    };

    std::vector<std::pair<unsigned int, unsigned int>> candidates;
    std::vector<bool>                                  requested;
    if (!parameters.pairs.empty())
      for (const auto &p : parameters.pairs)
        {
          candidates.emplace_back(index_of(p.first), index_of(p.second));
          requested.push_back(true);
        }
    else if (parameters.automatic)
      for (unsigned int a = 0; a < n; ++a)
        for (unsigned int b = a + 1; b < n; ++b)
          {
            candidates.emplace_back(a, b);
            requested.push_back(false);
          }

    pairs.clear();
    for (unsigned int i = 0; i < candidates.size(); ++i)
      {
        const unsigned int a = candidates[i].first, b = candidates[i].second;
        if (is_excluded(a, b))
          continue;
        // three tolerances wide, so that near misses are reported
        const double g =
          3 * gap_length(std::max(max_face_diameter[a], max_face_diameter[b])) + 1e-12;
        const BoundingBox<3> box_a = inflated(bodies[a]->bounding_box, g);
        const BoundingBox<3> box_b = inflated(bodies[b]->bounding_box, g);
        if (!boxes_overlap(box_a, box_b))
          {
            MESHTIE_REQUIRE(!requested[i],
                            "Subsection Contact: the pair '" + bodies[a]->parameters.name +
                              ":" + bodies[b]->parameters.name +
                              "' is listed in 'Tie pairs', but the two bodies are "
                              "farther apart than the gap tolerance. Move the "
                              "bodies together or raise 'Gap tolerance'.");
            continue;
          }
        TiePairStatistics s;
        s.requested        = requested[i];
        const double rho_a = face_density(*bodies[a], box_b, comm);
        const double rho_b = face_density(*bodies[b], box_a, comm);
        const bool   a_is_slave =
          parameters.slave_as_listed ? true : (rho_a > rho_b * (1 + 1e-12) ? true :
                                               rho_b > rho_a * (1 + 1e-12) ? false :
                                                                             a > b);
        s.slave          = a_is_slave ? a : b;
        s.master         = a_is_slave ? b : a;
        s.slave_density  = a_is_slave ? rho_a : rho_b;
        s.master_density = a_is_slave ? rho_b : rho_a;
        pairs.push_back(s);
      }

    // The slave -> master graph of bodies must be acyclic (tie_pairs.h); a
    // pair whose preferred orientation would close a cycle is reversed
    // (reported), unless the user fixed the sides
    unsigned int closing = 0;
    if (!orient_acyclic(pairs, n, parameters.slave_as_listed, closing))
      throw InputError("Subsection Contact: with 'Slave side = first listed' the pair '" +
                       bodies[pairs[closing].slave]->parameters.name + ":" +
                       bodies[pairs[closing].master]->parameters.name +
                       "' closes a cycle of slave-master pairs, which would make "
                       "the tie constraints circular. Reorder the pairs in 'Tie "
                       "pairs' so that no body is, through a chain of pairs, its "
                       "own master.");
    for (auto &p : pairs)
      p.mortar = parameters.method_of(bodies[p.slave]->parameters.name,
                                      bodies[p.master]->parameters.name) ==
                 ContactParameters::Method::mortar;

    // a slave coarser than its master (forced by the user) gives node-to-face
    // ties that do not converge: refuse beyond the limit unless told otherwise
    if (parameters.slave_as_listed && parameters.coarser_slave_limit > 0)
      for (const auto &p : pairs)
        if (!p.mortar)
          {
            const double ratio = p.master_density / std::max(p.slave_density, 1e-300);
            if (ratio > parameters.coarser_slave_limit)
              {
                std::ostringstream o;
                o << "Subsection Contact: 'Slave side = first listed' makes '"
                  << bodies[p.slave]->parameters.name << "' the slave of '"
                  << bodies[p.master]->parameters.name << "', but it has " << std::setprecision(3)
                  << ratio << " times fewer face DoFs per length on the contact region (limit "
                  << "'Coarser slave limit' = " << parameters.coarser_slave_limit
                  << "). Node-to-face ties with a coarser slave do not converge and give "
                     "wrong answers. Swap the pair in 'Tie pairs', use 'Slave side = denser', "
                     "use 'Tie method = mortar', or set 'Coarser slave limit = 0' if you mean "
                     "it.";
                throw InputError(o.str());
              }
          }
  }

  void
  Ties::build(const std::function<bool(types::global_dof_index)> &              is_constrained,
              const std::function<const HangingLine *(types::global_dof_index)> &hanging)
  {
    hanging_line = hanging ? hanging : [](const types::global_dof_index) -> const HangingLine * {
      return nullptr;
    };
    lines.clear();
    nodes.clear();
    surface = MasterSurface();
    select_pairs();
    if (pairs.empty())
      return;

    // master faces near each slave body
    for (unsigned int m = 0; m < bodies.size(); ++m)
      {
        bool           any = false;
        BoundingBox<3> region;
        for (const auto &p : pairs)
          if (p.master == m)
            {
              const BoundingBox<3> box =
                inflated(bodies[p.slave]->bounding_box,
                         3 * gap_length(max_face_diameter[m]) + 1e-12);
              if (!any)
                region = box;
              else
                region.merge_with(box);
              any = true;
            }
        if (any)
          surface.add_faces(*bodies[m], dof_map, region,
                            [this, m](const types::boundary_id id) { return on_surface(m, id); },
                            comm);
      }
    surface.build_index();

    const NodeToFaceRule rule(parameters.rigid_correction);
    bool mortar = false;
    for (const auto &p : pairs)
      mortar = mortar || p.mortar;
    std::map<types::global_dof_index, MortarRow> mortar_rows;
    const double         cos_angle = std::cos(parameters.normal_angle * numbers::PI / 180.);

    for (unsigned int s = 0; s < bodies.size(); ++s)
      {
        std::vector<unsigned int> pair_ids;
        for (unsigned int i = 0; i < pairs.size(); ++i)
          if (pairs[i].slave == s)
            pair_ids.push_back(i);
        if (pair_ids.empty())
          continue;
        const Body &       body = *bodies[s];
        const unsigned int ns   = body.scalar_fe.n_dofs_per_cell();

        // outward normals of all boundary faces at their nodes, summed per node
        // key: global index of the x component of a node
        // (at edges and corners a node has several boundary faces: the
        // normal criterion holds if it holds for one of them)
        std::map<types::global_dof_index, std::vector<Tensor<1, 3>>> normal_of;
        std::map<types::global_dof_index, std::pair<Point<3>, std::array<types::global_dof_index, 3>>>
          node_of;
        FEValues<3> fv(body.mapping(),
                       body.scalar_fe,
                       Quadrature<3>(body.scalar_fe.get_unit_support_points()),
                       update_quadrature_points | update_inverse_jacobians);
        std::vector<types::global_dof_index> indices(body.fe.n_dofs_per_cell());
        for (const auto &cell : body.dof_handler.active_cell_iterators())
          if (!cell->is_artificial() && cell->at_boundary())
            {
              bool evaluated = false;
              for (const auto f : cell->face_indices())
                if (cell->face(f)->at_boundary() && on_surface(s, cell->face(f)->boundary_id()))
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
                          const auto local = indices[body.fe.component_to_system_index(0, k)];
                          if (!body.locally_owned_dofs.is_element(local))
                            continue;
                          Tensor<1, 3> n =
                            transpose(Tensor<2, 3>(fv.inverse_jacobian(k))) * nref;
                          n /= n.norm();
                          const auto key = dof_map.to_global(s, local);
                          normal_of[key].push_back(n);
                          auto &nd = node_of[key];
                          nd.first = fv.quadrature_point(k);
                          for (unsigned int c = 0; c < 3; ++c)
                            nd.second[c] = dof_map.to_global(
                              s, indices[body.fe.component_to_system_index(c, k)]);
                        }
                  }
            }

        for (const auto &entry : normal_of)
          {
            const Point<3> &   x   = node_of[entry.first].first;
            const std::vector<Tensor<1, 3>> &slave_normals = entry.second;
            SlaveNode          node;
            node.body     = s;
            node.position = x;
            node.dofs     = node_of[entry.first].second;
            double       best_distance = std::numeric_limits<double>::max();
            double       nearest       = std::numeric_limits<double>::max();
            bool         near          = false;
            bool         unconverged   = false;
            unsigned int best_pair     = 0;
            for (const unsigned int pi : pair_ids)
              {
                const unsigned int m = pairs[pi].master;
                const double       g = gap_length(max_face_diameter[m]);
                // search three tolerances wide, to report untied nodes near a contact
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
                    if (!surface.may_project(fi, x, 3 * gf + 1e-12 * face.diameter,
                                             parameters.inside_tolerance))
                      continue;
                    const Projection proj =
                      surface.project(face, x, parameters.inside_tolerance);
                    if (!proj.inside)
                      continue;
                    if (!proj.converged)
                      {
                        // never dropped unseen: a node near a face whose
                        // projection failed is a contact node, reported untied
                        if (proj.distance <= 3 * gf + 1e-12 * face.diameter)
                          {
                            near        = true;
                            unconverged = true;
                            nearest     = std::min(nearest, proj.distance);
                          }
                        continue;
                      }
                    bool facing = false;
                    for (const auto &n_s : slave_normals)
                      facing = facing || (proj.normal * n_s <= -cos_angle);
                    // a contact node: it faces a master face and projects
                    // inside it not much farther than the gap tolerance
                    if (!facing || proj.distance > 3 * gf + 1e-12 * face.diameter)
                      continue;
                    near    = true;
                    nearest = std::min(nearest, proj.distance);
                    if (proj.distance > gf + 1e-12 * face.diameter)
                      continue;
                    // a clearly closer face wins; of equally close faces the
                    // first pair's (in the order of the pairs), and of one master
                    // (a node over a master edge) the first face in mesh order,
                    // so that the choice does not depend on the order the search
                    // finds them in (which follows the coordinates: a moved or
                    // rotated scene would take the other face's rotation W_m)
                    const double tie_tolerance = 1e-12 * face.diameter;
                    if (proj.distance < best_distance - tie_tolerance ||
                        (node.tied && node.master == m &&
                         proj.distance <= best_distance + tie_tolerance && fi < node.face))
                      {
                        best_distance   = proj.distance;
                        node.tied       = true;
                        node.master     = m;
                        node.face       = fi;
                        node.projection = proj;
                        node.signed_gap = (x - proj.point) * proj.normal;
                        best_pair       = pi;
                      }
                  }
              }
            if (!near)
              continue;
            if (!node.tied)
              {
                TiePairStatistics &st = pairs[pair_ids[0]];
                st.contact_nodes += 1;
                st.untied += 1;
                st.unconverged += unconverged ? 1 : 0;
                if (nearest < std::numeric_limits<double>::max())
                  st.max_untied_distance = std::max(st.max_untied_distance, nearest);
                nodes.push_back(node);
                continue;
              }
            TiePairStatistics &st = pairs[best_pair];
            st.contact_nodes += 1;
            st.tied += 1;
            st.max_gap     = std::max(st.max_gap, node.signed_gap);
            st.max_overlap = std::max(st.max_overlap, -node.signed_gap);
            const auto three =
              rule.lines(node.dofs, x, surface.faces[node.face], node.projection);
            for (const auto &line : three)
              if (this->hanging(line.row))
                st.dropped_hanging += 1;
              else if (is_constrained(line.row))
                st.dropped_constrained += 1;
              else if (!st.mortar)
                lines.push_back(line);
            nodes.push_back(node);
          }
        std::vector<unsigned int> mortar_pairs;
        for (const unsigned int pi : pair_ids)
          if (pairs[pi].mortar)
            mortar_pairs.push_back(pi);
        if (!mortar_pairs.empty())
          build_mortar_rows(s, mortar_pairs, is_constrained, mortar_rows);
      }
    if (mortar)
      finish_mortar_lines(mortar_rows, is_constrained);

    for (auto &st : pairs)
      {
        st.contact_nodes       = Utilities::MPI::sum(st.contact_nodes, comm);
        st.tied                = Utilities::MPI::sum(st.tied, comm);
        st.untied              = Utilities::MPI::sum(st.untied, comm);
        st.edge_only           = Utilities::MPI::sum(st.edge_only, comm);
        st.unconverged         = Utilities::MPI::sum(st.unconverged, comm);
        st.dropped_constrained = Utilities::MPI::sum(st.dropped_constrained, comm);
        st.dropped_hanging     = Utilities::MPI::sum(st.dropped_hanging, comm);
        st.max_gap             = Utilities::MPI::max(st.max_gap, comm);
        st.max_overlap         = Utilities::MPI::max(st.max_overlap, comm);
        st.max_untied_distance = Utilities::MPI::max(st.max_untied_distance, comm);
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


  namespace
  {
    /**
     * The change of the coefficients c_ij = M_ij / D_i of every row of one
     * face between two integrations of the face, sum_j |c_ij - c'_ij| (the
     * coefficients of a row sum to one, so this is relative), times D_i,
     * into the rows of @p a.
     */
    void
    coefficient_change(std::map<types::global_dof_index, MortarRow> &a,
                       std::map<types::global_dof_index, MortarRow> &b)
    {
      for (auto &ra : a)
        {
          auto it = b.find(ra.first);
          MortarRow empty;
          MortarRow &rb = (it == b.end() ? empty : it->second);
          ra.second.compress();
          rb.compress();
          const double da = ra.second.d, db = rb.d;
          if (!(da > 0) || !(db > 0))
            {
              ra.second.change = std::abs(da);
              continue;
            }
          double sum = 0;
          auto   ea = ra.second.entries.begin(), eb = rb.entries.begin();
          while (ea != ra.second.entries.end() || eb != rb.entries.end())
            if (eb == rb.entries.end() || (ea != ra.second.entries.end() && ea->first < eb->first))
              sum += std::abs((ea++)->second / da);
            else if (ea == ra.second.entries.end() || eb->first < ea->first)
              sum += std::abs((eb++)->second / db);
            else
              {
                sum += std::abs(ea->second / da - eb->second / db);
                ++ea;
                ++eb;
              }
          ra.second.change = std::abs(da) * sum;
        }
    }
  } // namespace

  void
  Ties::build_mortar_rows(const unsigned int                                   s,
                          const std::vector<unsigned int> &                    pair_ids,
                          const std::function<bool(types::global_dof_index)> &is_constrained,
                          std::map<types::global_dof_index, MortarRow> &       rows)
  {
    const Body &body = *bodies[s];
    // which nodes are tied (decided by their owners), known on every face here
    LinearAlgebra::distributed::Vector<double> tied_flag(body.locally_owned_dofs,
                                                         body.locally_relevant_dofs,
                                                         comm);
    for (const auto &node : nodes)
      if (node.body == s && node.tied && is_mortar(node))
        tied_flag(dof_map.owned_to_local(s, node.dofs[0])) = 1.;
    tied_flag.update_ghost_values();

    const double cos_angle = std::cos(parameters.normal_angle * numbers::PI / 180.);
    const MortarIntegrator integrator(
      surface,
      parameters.rigid_correction,
      parameters.mortar_edge_subdivisions,
      parameters.mortar_element_based,
      cos_angle,
      [this](const double diameter) { return 3 * gap_length(diameter) + 1e-12 * diameter; });
    // the same integration with half the pieces per master edge, on the faces
    // that are not integrated exactly: an estimate of the integration error
    const unsigned int half_pieces = integrator.pieces() / 2;
    std::unique_ptr<MortarIntegrator> half;
    if (parameters.mortar_error_estimate && !parameters.mortar_element_based && half_pieces >= 1)
      half = std::make_unique<MortarIntegrator>(
        surface,
        parameters.rigid_correction,
        half_pieces,
        false,
        cos_angle,
        [this](const double diameter) { return 3 * gap_length(diameter) + 1e-12 * diameter; });
    mortar_pieces = integrator.pieces();
    std::map<types::global_dof_index, MortarRow> face_rows, half_rows;

    const unsigned int ns = body.scalar_fe.n_dofs_per_cell();
    FEValues<3>        fv(body.mapping(),
                   body.scalar_fe,
                   Quadrature<3>(body.scalar_fe.get_unit_support_points()),
                   update_quadrature_points);
    std::vector<types::global_dof_index> local(body.fe.n_dofs_per_cell());
    for (const auto &cell : body.dof_handler.active_cell_iterators())
      if (cell->is_locally_owned() && cell->at_boundary())
        {
          bool evaluated = false;
          MasterFace sf;
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary() && on_surface(s, cell->face(f)->boundary_id()))
              {
                const auto &fn = integrator.face_nodes(body.parameters.fe_degree, f);
                cell->get_dof_indices(local);
                std::vector<bool> tied(3 * fn.size(), false);
                bool              any = false;
                for (unsigned int j = 0; j < fn.size(); ++j)
                  {
                    const auto x_local = local[body.fe.component_to_system_index(0, fn[j])];
                    if (!(tied_flag(x_local) > 0.5))
                      continue;
                    // a node with every component given (a clamp) has no dual
                    // function: it is given to its neighbours, whose equations
                    // take its values. A node with some components free (a
                    // roller, in any orientation) keeps its dual functions, the
                    // equations of its constrained components are dropped for
                    // the roller's (Dirichlet wins): giving them away would make
                    // the neighbours' equations refer to components that a
                    // roller normal to a face not aligned with the axes couples
                    // to the node's tied ones, a cycle of constraints, and would
                    // make the answer depend on the orientation of the scene
                    bool all_constrained = true;
                    for (unsigned int c = 0; c < 3; ++c)
                      all_constrained =
                        all_constrained &&
                        is_constrained(dof_map.to_global(
                          s, local[body.fe.component_to_system_index(c, fn[j])]));
                    // a hanging node keeps its dual function: the face's dual
                    // basis stays biorthogonal to all its shape functions, and
                    // the node's equation goes to its coarse edge's DoFs
                    // (distribute_hanging_rows)
                    if (hanging(dof_map.to_global(
                          s, local[body.fe.component_to_system_index(0, fn[j])])))
                      all_constrained = false;
                    for (unsigned int c = 0; c < 3; ++c)
                      {
                        tied[c * fn.size() + j] = !all_constrained;
                        any                     = any || !all_constrained;
                      }
                  }
                if (!any)
                  continue;
                if (!evaluated)
                  {
                    fv.reinit(typename Triangulation<3>::cell_iterator(cell));
                    sf.points = fv.get_quadrature_points();
                    sf.dofs.resize(3 * ns);
                    for (unsigned int c = 0; c < 3; ++c)
                      for (unsigned int k = 0; k < ns; ++k)
                        sf.dofs[c * ns + k] =
                          dof_map.to_global(s, local[body.fe.component_to_system_index(c, k)]);
                    sf.body   = s;
                    sf.degree = body.parameters.fe_degree;
                    evaluated = true;
                  }
                sf.face_no  = f;
                sf.center   = cell->face(f)->center(true);
                sf.diameter = cell->face(f)->diameter();
                std::vector<unsigned int> candidates;
                for (const unsigned int pi : pair_ids)
                  {
                    const unsigned int m = pairs[pi].master;
                    const auto         c = surface.candidates(
                      sf.center, 0.5 * sf.diameter + 3 * gap_length(max_face_diameter[m]) + 1e-12 * sf.diameter, m);
                    candidates.insert(candidates.end(), c.begin(), c.end());
                  }
                face_rows.clear();
                const MortarFaceResult r = integrator.integrate(sf, candidates, tied, face_rows);
                give_hanging_rows(sf.dofs, fn, ns, face_rows);
                if (!r.exact && half)
                  {
                    half_rows.clear();
                    half->integrate(sf, candidates, tied, half_rows);
                    give_hanging_rows(sf.dofs, fn, ns, half_rows);
                    coefficient_change(face_rows, half_rows);
                    ++mortar_curved_faces;
                  }
                for (auto &fr : face_rows)
                  {
                    MortarRow &row = rows[fr.first];
                    row.d += fr.second.d;
                    row.d_full += fr.second.d_full;
                    row.moment += fr.second.moment;
                    row.change += fr.second.change;
                    row.entries.insert(row.entries.end(),
                                       fr.second.entries.begin(),
                                       fr.second.entries.end());
                  }
                for (const unsigned int pi : pair_ids)
                  {
                    const auto it = r.covered_area.find(pairs[pi].master);
                    if (it != r.covered_area.end())
                      {
                        pairs[pi].mortar_area += it->second;
                        pairs[pi].mortar_faces += 1;
                      }
                  }
                mortar_dropped_segments += r.dropped_segments;
                mortar_unstable += r.unstable_nodes;
              }
        }
  }

  void
  Ties::finish_mortar_lines(std::map<types::global_dof_index, MortarRow> &       rows,
                            const std::function<bool(types::global_dof_index)> &is_constrained)
  {
    // rows of DoFs owned elsewhere go to their owners
    const unsigned int my_rank = Utilities::MPI::this_mpi_process(comm);
    std::map<unsigned int, std::vector<std::pair<types::global_dof_index, MortarRow>>> send;
    for (auto it = rows.begin(); it != rows.end();)
      {
        const unsigned int owner = dof_map.owner(it->first);
        if (owner != my_rank)
          {
            it->second.compress();
            send[owner].emplace_back(it->first, std::move(it->second));
            it = rows.erase(it);
          }
        else
          ++it;
      }
    if (Utilities::MPI::n_mpi_processes(comm) > 1)
      for (const auto &from : Utilities::MPI::some_to_some(comm, send))
        for (const auto &r : from.second)
          {
            MortarRow &row = rows[r.first];
            row.d += r.second.d;
            row.d_full += r.second.d_full;
            row.moment += r.second.moment;
            row.change += r.second.change;
            row.entries.insert(row.entries.end(), r.second.entries.begin(), r.second.entries.end());
          }
    // the owned tied nodes by the global index of each of their DoFs
    std::map<types::global_dof_index, std::pair<const SlaveNode *, unsigned int>> node_of;
    for (const auto &node : nodes)
      if (node.tied && is_mortar(node))
        for (unsigned int c = 0; c < 3; ++c)
          node_of[node.dofs[c]] = {&node, c};
    // the slave faces that overlap each pair's master, over all ranks
    std::vector<unsigned long long> overlapping(pairs.size());
    for (unsigned int pi = 0; pi < pairs.size(); ++pi)
      overlapping[pi] = Utilities::MPI::sum(pairs[pi].mortar_faces, comm);
    // a tied node none of whose free DoFs has a row: no face around it
    // overlaps the master (it meets the master along an edge or at a point,
    // within the tolerances): there is no area to tie, so it is not tied.
    // A node whose own master overlaps no slave face at all but whose DoFs
    // are tied through the faces of other masters (a panel's edge on a
    // plate's rim, its faces on the rails) is tied, but not to that master.
    for (auto &node : nodes)
      if (node.tied && is_mortar(node))
        {
          const unsigned int pi = pair_index(node.body, node.master);
          if (overlapping[pi] == 0)
            {
              bool with_row = false;
              for (unsigned int c = 0; c < 3; ++c)
                with_row = with_row || rows.count(node.dofs[c]) > 0;
              if (with_row)
                {
                  node.edge_only = true;
                  pairs[pi].tied -= 1;
                  pairs[pi].edge_only += 1;
                  continue;
                }
            }
          unsigned int free = 0, with_row = 0;
          for (unsigned int c = 0; c < 3; ++c)
            if (!is_constrained(node.dofs[c]))
              {
                ++free;
                with_row += rows.count(node.dofs[c]);
              }
          if (free > 0 && with_row == 0)
            {
              node.tied      = false;
              node.edge_only = true;
              TiePairStatistics &st = pairs[pair_index(node.body, node.master)];
              st.tied -= 1;
              st.edge_only += 1;
              for (unsigned int c = 0; c < 3; ++c)
                node_of.erase(node.dofs[c]);
            }
        }
    // a tied DoF without a row: every face around it lost its overlap
    for (const auto &n : node_of)
      if (!is_constrained(n.first) && rows.find(n.first) == rows.end())
        ++mortar_weak_nodes;
    for (auto &r : rows)
      {
        if (is_constrained(r.first))
          // a roller's component (see build_mortar_rows): the roller wins
          continue;
        MortarRow &row = r.second;
        if (parameters.rigid_correction && row.moment.norm() > 0)
          {
            // + W_m(x_p) R_i: coefficient of u_{k,e} is
            //   1/2 (delta_ce grad phi_k . R - d_c phi_k R_e)
            const auto it = node_of.find(r.first);
            AssertThrow(it != node_of.end(), ExcInternalError());
            const SlaveNode &  node = *it->second.first;
            const unsigned int c    = it->second.second;
            const MasterFace & mf   = surface.faces[node.face];
            const unsigned int nsm  = node.projection.values.size();
            const Tensor<1, 3> &R   = row.moment;
            for (unsigned int k = 0; k < nsm; ++k)
              {
                const Tensor<1, 3> &g = node.projection.gradients[k];
                for (unsigned int e = 0; e < 3; ++e)
                  {
                    const double w = 0.5 * ((c == e ? g * R : 0.) - g[c] * R[e]);
                    if (w != 0)
                      row.entries.emplace_back(mf.dofs[e * nsm + k], w);
                  }
              }
          }
        if (!(row.d > 1e-2 * row.d_full))
          {
            // the node's tied faces are barely covered: a constraint would be
            // ill-conditioned, so the node stays free (reported)
            ++mortar_weak_nodes;
            continue;
          }
        row.compress();
        mortar_integration_change = std::max(mortar_integration_change, row.change / row.d);
        TieLine line;
        line.row  = r.first;
        line.area = row.d;
        double big = 0;
        for (const auto &e : row.entries)
          big = std::max(big, std::abs(e.second));
        for (const auto &e : row.entries)
          if (std::abs(e.second) > 1e-14 * big && e.first != r.first)
            line.entries.emplace_back(e.first, e.second / row.d);
        lines.push_back(std::move(line));
      }
    mortar_weak_nodes       = Utilities::MPI::sum(mortar_weak_nodes, comm);
    mortar_hanging_unshared = Utilities::MPI::sum(mortar_hanging_unshared, comm);
    mortar_dropped_segments = Utilities::MPI::sum(mortar_dropped_segments, comm);
    mortar_unstable         = Utilities::MPI::sum(mortar_unstable, comm);
    mortar_curved_faces       = Utilities::MPI::sum(mortar_curved_faces, comm);
    mortar_integration_change = Utilities::MPI::max(mortar_integration_change, comm);
    for (unsigned int pi = 0; pi < pairs.size(); ++pi)
      {
        pairs[pi].mortar_area  = Utilities::MPI::sum(pairs[pi].mortar_area, comm);
        pairs[pi].mortar_faces = overlapping[pi];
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
          const Body &       b = *bodies[node.body];
          const auto         j = node.dofs[0] - dof_map.first_owned(node.body);
          const std::array<unsigned int, 4> link = {
            {node.body, b.piece_of_owned_dof[j], node.master, surface.faces[node.face].piece}};
          mine.insert(link);
        }
    std::set<std::array<unsigned int, 4>> all;
    for (const auto &list :
         Utilities::MPI::all_gather(comm, std::vector<std::array<unsigned int, 4>>(mine.begin(), mine.end())))
      all.insert(list.begin(), list.end());
    return {all.begin(), all.end()};
  }
} // namespace meshtie
