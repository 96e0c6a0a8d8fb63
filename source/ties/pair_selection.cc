#include <deal.II/base/mpi.h>
#include <deal.II/base/mpi.templates.h>

#include <deal.II/fe/fe_values.h>

#include <deal.II/lac/la_parallel_vector.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/ties/tie_pairs.h>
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

// Which body pairs are tied and which side of each is the slave: the
// candidates (listed, or every pair whose boxes come within the gap
// tolerance), the denser side as slave unless its faces are wider than the
// joint (the area of each side on the other), orientations without a cycle,
// and the refusal of a coarser slave the user forced.
namespace meshtie
{
  namespace
  {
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
  Ties::compute_max_face_diameters()
  {
    max_face_diameter.assign(bodies.size(), 0.);
    for (unsigned int b = 0; b < bodies.size(); ++b)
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
  }

  std::vector<std::pair<std::pair<unsigned int, unsigned int>, bool>>
  Ties::candidate_pairs() const
  {
    const unsigned int n        = bodies.size();
    auto               index_of = [&](const std::string &name) {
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
    std::vector<std::pair<std::pair<unsigned int, unsigned int>, bool>>
      candidates;
    if (!parameters.pairs.empty())
      for (const auto &p : parameters.pairs)
        candidates.push_back({{index_of(p.first), index_of(p.second)}, true});
    else if (parameters.automatic)
      for (unsigned int a = 0; a < n; ++a)
        for (unsigned int b = a + 1; b < n; ++b)
          candidates.push_back({{a, b}, false});
    std::vector<std::pair<std::pair<unsigned int, unsigned int>, bool>> kept;
    for (const auto &c : candidates)
      if (!is_excluded(c.first.first, c.first.second))
        kept.push_back(c);
    return kept;
  }

  TiePairStatistics
  Ties::orient_pair(const unsigned int    a,
                    const unsigned int    b,
                    const bool            requested,
                    const double          g,
                    const BoundingBox<3> &box_a,
                    const BoundingBox<3> &box_b) const
  {
    TiePairStatistics s;
    s.requested             = requested;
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
    return s;
  }

  void
  Ties::check_coarser_slaves() const
  {
    // a slave coarser than its master (forced by the user) gives node-to-face
    // ties that do not converge: refuse beyond the limit unless told otherwise
    if (!parameters.slave_as_listed || !(parameters.coarser_slave_limit > 0))
      return;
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
  Ties::select_pairs()
  {
    compute_max_face_diameters();
    pairs.clear();
    for (const auto &c : candidate_pairs())
      {
        const unsigned int a = c.first.first, b = c.first.second;
        // three tolerances wide, so that near misses are reported
        const double g =
          3 * gap_length(std::max(max_face_diameter[a], max_face_diameter[b])) +
          1e-12;
        const BoundingBox<3> box_a = inflated(bodies[a]->bounding_box, g);
        const BoundingBox<3> box_b = inflated(bodies[b]->bounding_box, g);
        if (!boxes_overlap(box_a, box_b))
          {
            MESHTIE_REQUIRE(
              !c.second,
              "Subsection Contact: the pair '" + bodies[a]->parameters.name +
                ":" + bodies[b]->parameters.name +
                "' is listed in 'Tie pairs', but the two bodies are "
                "farther apart than the gap tolerance. Move the "
                "bodies together or raise 'Gap tolerance'.");
            continue;
          }
        pairs.push_back(orient_pair(a, b, c.second, g, box_a, box_b));
      }

    // The slave -> master graph of bodies must be acyclic (tie_pairs.h); a
    // pair whose preferred orientation would close a cycle is reversed
    // (reported), unless the user fixed the sides
    unsigned int closing = 0;
    if (!orient_acyclic(
          pairs, bodies.size(), parameters.slave_as_listed, closing))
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
    check_coarser_slaves();
  }
} // namespace meshtie
