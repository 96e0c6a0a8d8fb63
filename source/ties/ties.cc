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

  namespace
  {
    BoundingBox<3>
    inflated(const BoundingBox<3> &box, const double amount)
    {
      BoundingBox<3> b = box;
      b.extend(amount);
      return b;
    }

    /** p / (mean diameter of the boundary faces of @p body inside @p region).
     */
    double
    face_density(const Body           &body,
                 const BoundingBox<3> &region,
                 const MPI_Comm        comm)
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

    /** The corners of a boundary face, in deal.II's order (0, 1, 2, 3 =
     * lexicographic), then its centre on the body's geometry (the mapping's,
     * curved faces too). */
    using FaceCorners = std::array<double, 15>;

    /** The tie-surface boundary faces of @p body whose bounding boxes meet @p
     * region (owned cells). */
    std::vector<FaceCorners>
    surface_faces(const Body                                    &body,
                  const BoundingBox<3>                          &region,
                  const std::function<bool(types::boundary_id)> &on_surface)
    {
      std::vector<FaceCorners> faces;
      for (const auto &cell : body.triangulation->active_cell_iterators())
        if (cell->is_locally_owned() && cell->at_boundary())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary() &&
                on_surface(cell->face(f)->boundary_id()) &&
                boxes_overlap(cell->face(f)->bounding_box(), region))
              {
                FaceCorners c;
                for (unsigned int v = 0; v < 4; ++v)
                  for (unsigned int d = 0; d < 3; ++d)
                    c[3 * v + d] = cell->face(f)->vertex(v)[d];
                Point<3> unit(0.5, 0.5, 0.5);
                unit[f / 2] = f % 2;
                const Point<3> mid =
                  body.mapping().transform_unit_to_real_cell(cell, unit);
                for (unsigned int d = 0; d < 3; ++d)
                  c[12 + d] = mid[d];
                faces.push_back(c);
              }
      return faces;
    }

    Point<3>
    corner(const FaceCorners &c, const unsigned int v)
    {
      return Point<3>(c[3 * v], c[3 * v + 1], c[3 * v + 2]);
    }

    /** Distance from @p p to the triangle (a, b, c) (the closest point by
     * regions). */
    double
    triangle_distance(const Point<3> &p,
                      const Point<3> &a,
                      const Point<3> &b,
                      const Point<3> &c)
    {
      const Tensor<1, 3> ab = b - a, ac = c - a, ap = p - a;
      const double       d1 = ab * ap, d2 = ac * ap;
      if (d1 <= 0 && d2 <= 0)
        return p.distance(a);
      const Tensor<1, 3> bp = p - b;
      const double       d3 = ab * bp, d4 = ac * bp;
      if (d3 >= 0 && d4 <= d3)
        return p.distance(b);
      const double vc = d1 * d4 - d3 * d2;
      if (vc <= 0 && d1 >= 0 && d3 <= 0)
        return p.distance(a + (d1 / (d1 - d3)) * ab);
      const Tensor<1, 3> cp = p - c;
      const double       d5 = ab * cp, d6 = ac * cp;
      if (d6 >= 0 && d5 <= d6)
        return p.distance(c);
      const double vb = d5 * d2 - d1 * d6;
      if (vb <= 0 && d2 >= 0 && d6 <= 0)
        return p.distance(a + (d2 / (d2 - d6)) * ac);
      const double va = d3 * d6 - d5 * d4;
      if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return p.distance(b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b));
      const double denom = 1. / (va + vb + vc);
      return p.distance(a + (vb * denom) * ab + (vc * denom) * ac);
    }

    /**
     * The area of the faces of @p mine that lie wholly (centre and corners)
     * within @p tol of the faces @p other (each face as four triangles from
     * its corners to its centre on the geometry) that
     * faces it (normals opposed within the normal angle: |n_a . n_b| >=
     * @p cos_angle; deal.II's face orientation gives the sign, so it is not
     * used), summed over the ranks. Side faces next to the joint, coplanar with
     * the other body's side faces, do not count.
     */
    /** The unit normal of a face from its diagonals (the sign as the corners
     * give it). */
    Tensor<1, 3>
    face_normal(const FaceCorners &f)
    {
      const Tensor<1, 3> n = cross_product_3d(corner(f, 3) - corner(f, 0),
                                              corner(f, 2) - corner(f, 1));
      return n / std::max(n.norm(), 1e-300);
    }

    double
    area_on(const std::vector<FaceCorners> &mine,
            const std::vector<FaceCorners> &other,
            const double                    tol,
            const double                    cos_angle,
            const MPI_Comm                  comm)
    {
      // the other faces in a grid of cells wider than a face and the tolerance
      double h = 0;
      for (const auto &f : other)
        for (unsigned int v = 1; v < 4; ++v)
          h = std::max(h, corner(f, 0).distance(corner(f, v)));
      const double cell = h + 2 * tol + 1e-300;
      std::map<std::array<long, 3>, std::vector<unsigned int>> grid;
      const auto key = [&](const Point<3> &x) {
        return std::array<long, 3>{
          {static_cast<long>(std::floor(x[0] / cell)),
           static_cast<long>(std::floor(x[1] / cell)),
           static_cast<long>(std::floor(x[2] / cell))}};
      };
      const auto centre = [](const FaceCorners &f) { return corner(f, 4); };
      for (unsigned int i = 0; i < other.size(); ++i)
        grid[key(centre(other[i]))].push_back(i);
      // whether @p x lies within tol of a face of other that faces normal n
      const auto near = [&](const Point<3> &x, const Tensor<1, 3> &n) {
        const auto k = key(x);
        for (long i = -1; i <= 1; ++i)
          for (long j = -1; j <= 1; ++j)
            for (long l = -1; l <= 1; ++l)
              {
                const auto it = grid.find({{k[0] + i, k[1] + j, k[2] + l}});
                if (it == grid.end())
                  continue;
                for (const unsigned int o : it->second)
                  {
                    const auto &g = other[o];
                    if (std::abs(n * face_normal(g)) < cos_angle)
                      continue;
                    // the face as four triangles through its centre on the
                    // geometry (a curved face's sag a quarter of its chords')
                    const Point<3> m = corner(g, 4);
                    if (triangle_distance(x, corner(g, 0), corner(g, 1), m) <=
                          tol ||
                        triangle_distance(x, corner(g, 1), corner(g, 3), m) <=
                          tol ||
                        triangle_distance(x, corner(g, 3), corner(g, 2), m) <=
                          tol ||
                        triangle_distance(x, corner(g, 2), corner(g, 0), m) <=
                          tol)
                      return true;
                  }
              }
        return false;
      };
      double area = 0;
      for (const auto &f : mine)
        {
          // the whole face on the other side: its centre and its four corners
          const Tensor<1, 3> n  = face_normal(f);
          bool               on = near(centre(f), n);
          for (unsigned int v = 0; v < 4 && on; ++v)
            on = near(corner(f, v), n);
          if (on)
            area += 0.5 * cross_product_3d(corner(f, 3) - corner(f, 0),
                                           corner(f, 2) - corner(f, 1))
                            .norm();
        }
      return Utilities::MPI::sum(area, comm);
    }

    /** Every rank's @p faces, on every rank. */
    std::vector<FaceCorners>
    gathered(const std::vector<FaceCorners> &faces, const MPI_Comm comm)
    {
      if (Utilities::MPI::n_mpi_processes(comm) == 1)
        return faces;
      std::vector<FaceCorners> all;
      for (const auto &part : Utilities::MPI::all_gather(comm, faces))
        all.insert(all.end(), part.begin(), part.end());
      return all;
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
        for (const auto &cell :
             bodies[b]->triangulation->active_cell_iterators())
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
          3 * gap_length(std::max(max_face_diameter[a], max_face_diameter[b])) +
          1e-12;
        const BoundingBox<3> box_a = inflated(bodies[a]->bounding_box, g);
        const BoundingBox<3> box_b = inflated(bodies[b]->bounding_box, g);
        if (!boxes_overlap(box_a, box_b))
          {
            MESHTIE_REQUIRE(
              !requested[i],
              "Subsection Contact: the pair '" + bodies[a]->parameters.name +
                ":" + bodies[b]->parameters.name +
                "' is listed in 'Tie pairs', but the two bodies are "
                "farther apart than the gap tolerance. Move the "
                "bodies together or raise 'Gap tolerance'.");
            continue;
          }
        TiePairStatistics s;
        s.requested             = requested[i];
        const double rho_a      = face_density(*bodies[a], box_b, comm);
        const double rho_b      = face_density(*bodies[b], box_a, comm);
        bool         a_is_slave = parameters.slave_as_listed ?
                                    true :
                                    (rho_a > rho_b * (1 + 1e-12) ? true :
                                     rho_b > rho_a * (1 + 1e-12) ? false :
                                                                   a > b);
        // how much of each side's face area lies on the other: the denser side
        // stays the slave unless its faces are wider than the joint
        const auto on_a = [this, a](const types::boundary_id id) {
          return on_surface(a, id);
        };
        const auto on_b = [this, b](const types::boundary_id id) {
          return on_surface(b, id);
        };
        const std::vector<FaceCorners> faces_a =
          surface_faces(*bodies[a], box_b, on_a);
        const std::vector<FaceCorners> faces_b =
          surface_faces(*bodies[b], box_a, on_b);
        const double tol       = g;
        const double cos_angle = std::cos(parameters.normal_angle * M_PI / 180);
        const double area_a =
          area_on(faces_a, gathered(faces_b, comm), tol, cos_angle, comm);
        const double area_b =
          area_on(faces_b, gathered(faces_a, comm), tol, cos_angle, comm);
        if (!parameters.slave_as_listed)
          {
            // a clear case only (a quarter): the measure counts whole faces
            const double preferred = a_is_slave ? area_a : area_b;
            const double other     = a_is_slave ? area_b : area_a;
            if (preferred < 0.25 * other)
              {
                a_is_slave    = !a_is_slave;
                s.by_coverage = true;
              }
          }
        s.slave                = a_is_slave ? a : b;
        s.master               = a_is_slave ? b : a;
        s.slave_density        = a_is_slave ? rho_a : rho_b;
        s.master_density       = a_is_slave ? rho_b : rho_a;
        s.slave_area_on_master = a_is_slave ? area_a : area_b;
        s.master_area_on_slave = a_is_slave ? area_b : area_a;
        pairs.push_back(s);
      }

    // The slave -> master graph of bodies must be acyclic (tie_pairs.h); a
    // pair whose preferred orientation would close a cycle is reversed
    // (reported), unless the user fixed the sides
    unsigned int closing = 0;
    if (!orient_acyclic(pairs, n, parameters.slave_as_listed, closing))
      throw InputError(
        "Subsection Contact: with 'Slave side = first listed' the pair '" +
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
            const double ratio =
              p.master_density / std::max(p.slave_density, 1e-300);
            if (ratio > parameters.coarser_slave_limit)
              {
                std::ostringstream o;
                o << "Subsection Contact: 'Slave side = first listed' makes '"
                  << bodies[p.slave]->parameters.name << "' the slave of '"
                  << bodies[p.master]->parameters.name << "', but it has "
                  << std::setprecision(3) << ratio
                  << " times fewer face DoFs per length on the contact region (limit "
                  << "'Coarser slave limit' = "
                  << parameters.coarser_slave_limit
                  << "). Node-to-face ties with a coarser slave do not converge and give "
                     "wrong answers. Swap the pair in 'Tie pairs', use 'Slave side = denser', "
                     "use 'Tie method = mortar', or set 'Coarser slave limit = 0' if you mean "
                     "it.";
                throw InputError(o.str());
              }
          }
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
          surface.add_faces(
            *bodies[m],
            dof_map,
            region,
            [this, m](const types::boundary_id id) {
              return on_surface(m, id);
            },
            comm);
      }
    surface.build_index();

    const NodeToFaceRule rule(parameters.rigid_correction);
    bool                 mortar = false;
    for (const auto &p : pairs)
      mortar = mortar || p.mortar;
    std::map<types::global_dof_index, MortarRow> mortar_rows;
    const double                                 cos_angle =
      std::cos(parameters.normal_angle * numbers::PI / 180.);

    for (unsigned int s = 0; s < bodies.size(); ++s)
      {
        std::vector<unsigned int> pair_ids;
        for (unsigned int i = 0; i < pairs.size(); ++i)
          if (pairs[i].slave == s)
            pair_ids.push_back(i);
        if (pair_ids.empty())
          continue;
        const Body        &body = *bodies[s];
        const unsigned int ns   = body.scalar_fe.n_dofs_per_cell();

        // outward normals of all boundary faces at their nodes, summed per node
        // key: global index of the x component of a node
        // (at edges and corners a node has several boundary faces: the
        // normal criterion holds if it holds for one of them)
        std::map<types::global_dof_index, std::vector<Tensor<1, 3>>> normal_of;
        std::map<types::global_dof_index,
                 std::pair<Point<3>, std::array<types::global_dof_index, 3>>>
                                             node_of;
        FEValues<3>                          fv(body.mapping(),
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
                        fv.reinit(
                          typename Triangulation<3>::cell_iterator(cell));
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
                            transpose(Tensor<2, 3>(fv.inverse_jacobian(k))) *
                            nref;
                          n /= n.norm();
                          const auto key = dof_map.to_global(s, local);
                          normal_of[key].push_back(n);
                          auto &nd = node_of[key];
                          nd.first = fv.quadrature_point(k);
                          for (unsigned int c = 0; c < 3; ++c)
                            nd.second[c] = dof_map.to_global(
                              s,
                              indices[body.fe.component_to_system_index(c, k)]);
                        }
                  }
            }

        for (const auto &entry : normal_of)
          {
            const Point<3>                  &x = node_of[entry.first].first;
            const std::vector<Tensor<1, 3>> &slave_normals = entry.second;
            SlaveNode                        node;
            node.body                  = s;
            node.position              = x;
            node.dofs                  = node_of[entry.first].second;
            double       best_distance = std::numeric_limits<double>::max();
            double       nearest       = std::numeric_limits<double>::max();
            bool         near          = false;
            bool         unconverged   = false;
            unsigned int best_pair     = 0;
            for (const unsigned int pi : pair_ids)
              {
                const unsigned int m = pairs[pi].master;
                const double       g = gap_length(max_face_diameter[m]);
                // search three tolerances wide, to report untied nodes near a
                // contact
                if (!inflated(bodies[m]->bounding_box, 3 * g + 1e-12)
                       .point_inside(x))
                  continue;
                for (const unsigned int fi :
                     surface.candidates(x, 3 * g + 1e-12, m))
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
                    if (!facing ||
                        proj.distance > 3 * gf + 1e-12 * face.diameter)
                      continue;
                    near    = true;
                    nearest = std::min(nearest, proj.distance);
                    if (proj.distance > gf + 1e-12 * face.diameter)
                      continue;
                    // a clearly closer face wins; of equally close faces the
                    // first pair's (in the order of the pairs), and of one
                    // master (a node over a master edge) the first face in mesh
                    // order, so that the choice does not depend on the order
                    // the search finds them in (which follows the coordinates:
                    // a moved or rotated scene would take the other face's
                    // rotation W_m)
                    const double tie_tolerance = 1e-12 * face.diameter;
                    if (proj.distance < best_distance - tie_tolerance ||
                        (node.tied && node.master == m &&
                         proj.distance <= best_distance + tie_tolerance &&
                         fi < node.face))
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
                  st.max_untied_distance =
                    std::max(st.max_untied_distance, nearest);
                nodes.push_back(node);
                continue;
              }
            TiePairStatistics &st = pairs[best_pair];
            st.contact_nodes += 1;
            st.tied += 1;
            st.max_gap       = std::max(st.max_gap, node.signed_gap);
            st.max_overlap   = std::max(st.max_overlap, -node.signed_gap);
            const auto three = rule.lines(node.dofs,
                                          x,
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
