#include <deal.II/base/geometry_info.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/scene/gmsh_high_order.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>

#include "gmsh_topology.h"

namespace meshtie
{
  namespace
  {
    // gmsh's reference hexahedron [-1, 1]^3: corners, then the mid-edge
    // nodes, the face centres and the centre (hex27; hex20 has the first 20)
    const int corner_eta[8][3] = {{-1, -1, -1},
                                  {1, -1, -1},
                                  {1, 1, -1},
                                  {-1, 1, -1},
                                  {-1, -1, 1},
                                  {1, -1, 1},
                                  {1, 1, 1},
                                  {-1, 1, 1}};

    /** Reference coordinates (-1, 0, 1 in each direction) of gmsh hex node @p
     * k. */
    std::array<int, 3>
    node_eta(const unsigned int k)
    {
      std::array<int, 3> e{{0, 0, 0}};
      if (k < 8)
        for (unsigned int d = 0; d < 3; ++d)
          e[d] = corner_eta[k][d];
      else if (k < 20)
        for (unsigned int d = 0; d < 3; ++d)
          e[d] = (corner_eta[gmsh_hex_edges[k - 8][0]][d] +
                  corner_eta[gmsh_hex_edges[k - 8][1]][d]) /
                 2;
      else if (k < 26)
        for (unsigned int d = 0; d < 3; ++d)
          e[d] = (corner_eta[gmsh_hex_faces[k - 20][0]][d] +
                  corner_eta[gmsh_hex_faces[k - 20][2]][d] +
                  corner_eta[gmsh_hex_faces[k - 20][1]][d] +
                  corner_eta[gmsh_hex_faces[k - 20][3]][d]) /
                 4;
      return e;
    }

    double
    lagrange2(const int a, const double t)
    {
      return a == 0 ? 1 - t * t : 0.5 * t * (t + a);
    }

    /** gmsh's shape function of node @p k of a hex with @p n nodes (27 or 20)
     * at @p eta. */
    double
    shape(const unsigned int n, const unsigned int k, const double *eta)
    {
      const auto a = node_eta(k);
      if (n == 27)
        return lagrange2(a[0], eta[0]) * lagrange2(a[1], eta[1]) *
               lagrange2(a[2], eta[2]);
      if (n == 8)
        return 0.125 * (1 + a[0] * eta[0]) * (1 + a[1] * eta[1]) *
               (1 + a[2] * eta[2]);
      // 20-node serendipity
      if (k < 8)
        return 0.125 * (1 + a[0] * eta[0]) * (1 + a[1] * eta[1]) *
               (1 + a[2] * eta[2]) *
               (a[0] * eta[0] + a[1] * eta[1] + a[2] * eta[2] - 2);
      double v = 0.25;
      for (unsigned int d = 0; d < 3; ++d)
        v *= a[d] == 0 ? 1 - eta[d] * eta[d] : 1 + a[d] * eta[d];
      return v;
    }

    Point<3>
    interpolate(const std::vector<Point<3>> &nodes,
                const unsigned int           n,
                const double                *eta)
    {
      Point<3> x;
      for (unsigned int k = 0; k < n; ++k)
        x += shape(n, k, eta) * nodes[k];
      return x;
    }

    std::array<double, 24>
    corner_key(std::array<Point<3>, 8> p)
    {
      std::sort(p.begin(), p.end(), [](const Point<3> &a, const Point<3> &b) {
        return std::lexicographical_compare(&a[0], &a[0] + 3, &b[0], &b[0] + 3);
      });
      std::array<double, 24> k;
      for (unsigned int v = 0; v < 8; ++v)
        for (unsigned int d = 0; d < 3; ++d)
          k[3 * v + d] = p[v][d];
      return k;
    }

    /**
     * Every node of a second-order element (gmsh order) near where its
     * corners put it: a node order that is not gmsh's or a tangled element
     * would give a wrong geometry.
     */
    void
    check_node_positions(const std::vector<Point<3>> &nodes,
                         const std::string           &what)
    {
      const unsigned int n        = nodes.size();
      double             diameter = 0;
      for (unsigned int a = 0; a < 8; ++a)
        for (unsigned int b = a + 1; b < 8; ++b)
          diameter = std::max(diameter, nodes[a].distance(nodes[b]));
      for (unsigned int k = 8; k < n; ++k)
        {
          const auto     e         = node_eta(k);
          const double   eta[3]    = {double(e[0]), double(e[1]), double(e[2])};
          const Point<3> trilinear = interpolate(nodes, 8, eta);
          if (nodes[k].distance(trilinear) > 0.3 * diameter)
            throw InputError(
              what + ": node " + std::to_string(k + 1) +
              " of the second-order element "
              "with corners at " +
              std::to_string(nodes[0][0]) + ", " + std::to_string(nodes[0][1]) +
              ", " + std::to_string(nodes[0][2]) + " ... lies " +
              std::to_string(nodes[k].distance(trilinear) / diameter) +
              " element diameters from where its corners put it: the element is "
              "tangled or its nodes are not in gmsh's order.");
        }
    }
  } // namespace

  void
  HighOrderGeometry::initialize(const Triangulation<3> &coarse,
                                const GmshFile         &file,
                                const std::string      &what)
  {
    cells.clear();
    if (file.high_order_hexes.empty())
      return;
    std::map<std::array<double, 24>, unsigned int> element_of;
    for (unsigned int e = 0; e < file.high_order_hexes.size(); ++e)
      {
        std::array<Point<3>, 8> c;
        for (unsigned int v = 0; v < 8; ++v)
          c[v] = file.high_order_hexes[e][v];
        element_of.emplace(corner_key(c), e);
      }

    cells.resize(coarse.n_cells(0));
    std::set<int> types;
    for (const auto &cell : coarse.cell_iterators_on_level(0))
      {
        Cell &c = cells[cell->index()];
        for (unsigned int v = 0; v < 8; ++v)
          c.vertices[v] = cell->vertex(v);
        const auto it = element_of.find(corner_key(c.vertices));
        if (it == element_of.end())
          continue;
        const auto &nodes = file.high_order_hexes[it->second];
        // which gmsh corner each deal.II vertex is
        std::array<unsigned int, 8> g;
        for (unsigned int v = 0; v < 8; ++v)
          {
            g[v] = 8;
            for (unsigned int k = 0; k < 8; ++k)
              if (nodes[k] == c.vertices[v])
                g[v] = k;
            AssertThrow(g[v] < 8, ExcInternalError());
          }
        for (unsigned int d = 0; d < 3; ++d)
          {
            c.eta0[d] = corner_eta[g[0]][d];
            c.A[d][0] = corner_eta[g[1]][d] - corner_eta[g[0]][d];
            c.A[d][1] = corner_eta[g[2]][d] - corner_eta[g[0]][d];
            c.A[d][2] = corner_eta[g[4]][d] - corner_eta[g[0]][d];
          }
        // the corners must map to the corners: deal.II's and gmsh's
        // orderings describe the same hexahedron
        for (unsigned int v = 0; v < 8; ++v)
          {
            const Point<3> xi = GeometryInfo<3>::unit_cell_vertex(v);
            for (unsigned int d = 0; d < 3; ++d)
              if (c.eta0[d] + c.A[d][0] * xi[0] + c.A[d][1] * xi[1] +
                    c.A[d][2] * xi[2] !=
                  corner_eta[g[v]][d])
                throw InputError(
                  what + ": the corners of the second-order element at " +
                  std::to_string(cell->center()[0]) + ", " +
                  std::to_string(cell->center()[1]) + ", " +
                  std::to_string(cell->center()[2]) +
                  " are not ordered as a gmsh hexahedron.");
          }
        check_node_positions(nodes, what);
        c.curved = true;
        c.nodes  = nodes;
        types.insert(file.hex_types[it->second]);
      }
    type = types.count(12) ? 12 : 17;
    if (types.size() > 1)
      type = 0;

    check_shared_faces(coarse, what);
  }

  void
  HighOrderGeometry::check_shared_faces(const Triangulation<3> &coarse,
                                        const std::string      &what) const
  {
    // two cells that share a face by its corners must describe it alike:
    // second-order nodes of the face that differ (a crack written with the
    // corners shared, a file edited by hand) would leave a gap or an overlap
    // inside the body while its displacement stays continuous
    for (const auto &cell : coarse.cell_iterators_on_level(0))
      for (const auto f : cell->face_indices())
        {
          if (cell->at_boundary(f) ||
              cell->neighbor(f)->index() < cell->index())
            continue;
          const auto other = cell->neighbor(f);
          if (!cells[cell->index()].curved && !cells[other->index()].curved)
            continue;
          const unsigned int nf = cell->neighbor_of_neighbor(f);
          // 3 x 3 points of the face in each cell's unit coordinates, matched
          // by their trilinear (corner) positions, which the cells share
          const auto face_points = [](const unsigned int face) {
            std::vector<Point<3>> xi;
            const unsigned int    axis = face / 2;
            for (unsigned int a = 0; a < 3; ++a)
              for (unsigned int b = 0; b < 3; ++b)
                {
                  Point<3> p;
                  p[axis]           = face % 2;
                  p[(axis + 1) % 3] = 0.5 * a;
                  p[(axis + 2) % 3] = 0.5 * b;
                  xi.push_back(p);
                }
            return xi;
          };
          const auto corners = [](const Cell &c, const Point<3> &xi) {
            Point<3> x;
            for (unsigned int v = 0; v < 8; ++v)
              x +=
                GeometryInfo<3>::d_linear_shape_function(xi, v) * c.vertices[v];
            return x;
          };
          const Cell  &a = cells[cell->index()], &b = cells[other->index()];
          const auto   xa = face_points(f), xb = face_points(nf);
          const double size = cell->minimum_vertex_distance();
          for (const auto &pa : xa)
            {
              const Point<3> ca = corners(a, pa);
              for (const auto &pb : xb)
                if (corners(b, pb).distance(ca) <= 1e-9 * size)
                  {
                    const Point<3> ya = position(cell->index(), pa),
                                   yb = position(other->index(), pb);
                    const double gap  = ya.distance(yb);
                    if (gap > 1e-6 * size)
                      {
                        std::ostringstream o;
                        o.precision(6);
                        o << what << ": the second-order cells centred at ("
                          << cell->center()[0] << ", " << cell->center()[1]
                          << ", " << cell->center()[2] << ") and ("
                          << other->center()[0] << ", " << other->center()[1]
                          << ", " << other->center()[2]
                          << ") share the corners of a face but not its other nodes: at ("
                          << ya[0] << ", " << ya[1] << ", " << ya[2]
                          << ") their faces are " << gap << " apart ("
                          << gap / size
                          << " of the cell size). The body would have a gap or an overlap "
                             "there while its displacement stays continuous. If the cells "
                             "are meant to be joined, give them the same face nodes (in "
                             "gmsh: 'Coherence Mesh;'); if it is a crack, give its two sides "
                             "their own corner nodes too.";
                        throw InputError(o.str());
                      }
                  }
            }
        }
  }

  Point<3>
  HighOrderGeometry::position(const unsigned int coarse_index,
                              const Point<3>    &xi) const
  {
    const Cell &c = cells[coarse_index];
    if (!c.curved)
      {
        Point<3> x;
        for (unsigned int v = 0; v < 8; ++v)
          x += GeometryInfo<3>::d_linear_shape_function(xi, v) * c.vertices[v];
        return x;
      }
    double eta[3];
    for (unsigned int d = 0; d < 3; ++d)
      eta[d] =
        c.eta0[d] + c.A[d][0] * xi[0] + c.A[d][1] * xi[1] + c.A[d][2] * xi[2];
    return interpolate(c.nodes, c.nodes.size(), eta);
  }

  std::vector<Point<3>>
  HighOrderGeometry::positions(const Triangulation<3>::cell_iterator &cell,
                               const std::vector<Point<3>>           &xi) const
  {
    // the cell in its coarse ancestor's unit coordinates, x = o + s xi:
    // child i of a cell covers [o, o + 1/2]^3 of its parent,
    // o = (i & 1, i >> 1 & 1, i >> 2 & 1) / 2
    Point<3>                        o;
    double                          scale = 1;
    Triangulation<3>::cell_iterator c     = cell;
    while (c->level() > 0)
      {
        const auto   parent = c->parent();
        unsigned int i      = 0;
        while (parent->child(i) != c)
          ++i;
        for (unsigned int d = 0; d < 3; ++d)
          o[d] = 0.5 * (o[d] + ((i >> d) & 1));
        scale *= 0.5;
        c = parent;
      }
    std::vector<Point<3>> x(xi.size());
    for (unsigned int q = 0; q < xi.size(); ++q)
      x[q] = position(c->index(), o + scale * xi[q]);
    return x;
  }
} // namespace meshtie
