#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/mesh_check.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace meshtie
{
  std::vector<unsigned int>
  coarse_mesh_pieces(const Triangulation<3> &coarse,
                     const std::string      &name,
                     const std::string      &source)
  {
    const std::vector<Point<3>> &vertices = coarse.get_vertices();
    const std::vector<bool>     &used     = coarse.get_used_vertices();

    // nodes at the same position that the cells do not share: sort the used
    // vertices by x and compare within a window of the tolerance
    // (max-norm distances: squares of lengths near 1e-300 underflow)
    const auto distance = [](const Point<3> &a, const Point<3> &b) {
      return std::max(
        {std::abs(a[0] - b[0]), std::abs(a[1] - b[1]), std::abs(a[2] - b[2])});
    };
    double h_min = std::numeric_limits<double>::max();
    for (const auto &cell : coarse.active_cell_iterators())
      for (unsigned int l = 0; l < cell->n_lines(); ++l)
        h_min = std::min(h_min,
                         distance(cell->line(l)->vertex(0),
                                  cell->line(l)->vertex(1)));
    const double tol = 1e-8 * h_min;
    // a hash grid of bins four tolerances wide: a duplicate lies in the
    // vertex's bin or a neighbour (sorting by one coordinate is quadratic on
    // meshes whose nodes share that coordinate)
    Point<3> lo = vertices.empty() ? Point<3>() : vertices[0];
    for (unsigned int v = 0; v < vertices.size(); ++v)
      if (used[v])
        for (unsigned int d = 0; d < 3; ++d)
          lo[d] = std::min(lo[d], vertices[v][d]);
    double extent = 0;
    for (unsigned int v = 0; v < vertices.size(); ++v)
      if (used[v])
        extent = std::max(extent, distance(vertices[v], lo));
    // (bin indices stay far below the range of long long)
    const double bin =
      std::max({tol > 0 ? 4 * tol : 1., extent / 1e15, 1e-300});
    const auto key =
      [&](const Point<3> &x, const int dx, const int dy, const int dz) {
        return std::array<long long, 3>{
          {static_cast<long long>(std::floor((x[0] - lo[0]) / bin)) + dx,
           static_cast<long long>(std::floor((x[1] - lo[1]) / bin)) + dy,
           static_cast<long long>(std::floor((x[2] - lo[2]) / bin)) + dz}};
      };
    struct Hash
    {
      std::size_t
      operator()(const std::array<long long, 3> &k) const
      {
        // splitmix64 finaliser over the three indices
        std::uint64_t h = 0x9E3779B97F4A7C15ULL;
        for (const long long v : k)
          {
            h ^= static_cast<std::uint64_t>(v) + 0x9E3779B97F4A7C15ULL +
                 (h << 6) + (h >> 2);
            h = (h ^ (h >> 30)) * 0xBF58476D1CE4E5B9ULL;
            h = (h ^ (h >> 27)) * 0x94D049BB133111EBULL;
            h ^= h >> 31;
          }
        return static_cast<std::size_t>(h);
      }
    };
    std::
      unordered_map<std::array<long long, 3>, std::vector<unsigned int>, Hash>
        grid;
    grid.reserve(vertices.size());
    unsigned long long duplicates = 0;
    Point<3>           first_duplicate;
    for (unsigned int v = 0; v < vertices.size(); ++v)
      if (used[v])
        {
          // a bin is four tolerances wide: only a vertex within a quarter
          // bin of a side can have a duplicate beyond that side
          int from[3], to[3];
          for (unsigned int d = 0; d < 3; ++d)
            {
              const double t = (vertices[v][d] - lo[d]) / bin;
              const double f = t - std::floor(t);
              from[d]        = f < 0.25 ? -1 : 0;
              to[d]          = f > 0.75 ? 1 : 0;
            }
          for (int dx = from[0]; dx <= to[0]; ++dx)
            for (int dy = from[1]; dy <= to[1]; ++dy)
              for (int dz = from[2]; dz <= to[2]; ++dz)
                {
                  const auto it = grid.find(key(vertices[v], dx, dy, dz));
                  if (it != grid.end())
                    for (const auto w : it->second)
                      if (distance(vertices[v], vertices[w]) <= tol)
                        {
                          if (duplicates == 0)
                            first_duplicate = vertices[w];
                          ++duplicates;
                        }
                }
          grid[key(vertices[v], 0, 0, 0)].push_back(v);
        }
    if (duplicates > 0)
      {
        std::ostringstream o;
        o << "Body '" << name << "': the mesh (" << source << ") has "
          << duplicates << " pair" << (duplicates > 1 ? "s" : "")
          << " of distinct nodes at the same position (the first at "
          << vec(first_duplicate)
          << "), so the cells on either side are not connected there and the body falls "
             "apart at them. Merge coincident nodes in the mesher (gmsh: 'Coherence Mesh;' "
             "or Geometry.Tolerance), or, if the parts are meant to be separate, give each "
             "part its own body: meshtie ties bodies to each other, not parts of one mesh.";
        throw InputError(o.str());
      }

    // pieces: union of the cells that share a vertex
    std::vector<unsigned int> parent(coarse.n_cells(0));
    std::iota(parent.begin(), parent.end(), 0u);
    const auto find = [&parent](unsigned int c) {
      while (parent[c] != c)
        c = parent[c] = parent[parent[c]];
      return c;
    };
    std::vector<unsigned int> cell_of_vertex(vertices.size(),
                                             numbers::invalid_unsigned_int);
    for (const auto &cell : coarse.cell_iterators_on_level(0))
      for (const auto v : cell->vertex_indices())
        {
          unsigned int &c = cell_of_vertex[cell->vertex_index(v)];
          if (c == numbers::invalid_unsigned_int)
            c = cell->index();
          else
            parent[find(cell->index())] = find(c);
        }
    std::vector<unsigned int> piece(parent.size()),
      label(parent.size(), numbers::invalid_unsigned_int);
    unsigned int n = 0;
    for (unsigned int c = 0; c < parent.size(); ++c)
      {
        const unsigned int r = find(c);
        if (label[r] == numbers::invalid_unsigned_int)
          label[r] = n++;
        piece[c] = label[r];
      }
    return piece;
  }

  CellGeometryReport
  check_cell_geometry(const Triangulation<3> &tria,
                      const Mapping<3>       &mapping,
                      const unsigned int      mapping_degree,
                      const std::string      &name,
                      const MPI_Comm          comm)
  {
    CellGeometryReport report;
    const FE_Q<3>      fe(1);
    // interior Gauss points, and the Gauss-Lobatto points with the vertices
    // (a tangled cell can be positive inside and negative at a corner)
    const std::vector<Quadrature<3>> rules    = {QGauss<3>(mapping_degree + 1),
                                                 QGaussLobatto<3>(mapping_degree +
                                                               1)};
    unsigned long long               inverted = 0, degenerate = 0;
    double                           worst = std::numeric_limits<double>::max();
    std::vector<std::pair<double, Point<3>>> values, sizes;
    Point<3>                                 lo, hi;
    for (unsigned int d = 0; d < 3; ++d)
      {
        lo[d] = std::numeric_limits<double>::max();
        hi[d] = -std::numeric_limits<double>::max();
      }
    std::vector<std::unique_ptr<FEValues<3>>> fvs;
    for (const auto &rule : rules)
      fvs.push_back(
        std::make_unique<FEValues<3>>(mapping, fe, rule, update_jacobians));
    for (const auto &cell : tria.active_cell_iterators())
      if (cell->is_locally_owned())
        {
          double cell_min = std::numeric_limits<double>::max();
          for (auto &fv : fvs)
            {
              fv->reinit(cell);
              for (unsigned int q = 0; q < fv->n_quadrature_points; ++q)
                {
                  // scaled first: determinants of cells near 1e-300 across
                  // underflow
                  Tensor<2, 3> T     = fv->jacobian(q);
                  double       scale = 0;
                  for (unsigned int d = 0; d < 3; ++d)
                    for (unsigned int e = 0; e < 3; ++e)
                      scale = std::max(scale, std::abs(T[d][e]));
                  if (scale > 0)
                    T /= scale;
                  double norms = 1;
                  for (unsigned int d = 0; d < 3; ++d)
                    {
                      Tensor<1, 3> col;
                      for (unsigned int e = 0; e < 3; ++e)
                        col[e] = T[e][d];
                      norms *= col.norm();
                    }
                  cell_min =
                    std::min(cell_min, norms > 0 ? determinant(T) / norms : 0.);
                }
            }
          if (cell_min <= 0)
            ++inverted;
          else if (cell_min < 1e-6)
            ++degenerate;
          worst = std::min(worst, cell_min);
          values.emplace_back(cell_min, cell->center());
          // (max-norm edge lengths: squares of lengths near 1e-300 underflow)
          double shortest = std::numeric_limits<double>::max();
          for (unsigned int l = 0; l < cell->n_lines(); ++l)
            {
              const Point<3> a = cell->line(l)->vertex(0),
                             b = cell->line(l)->vertex(1);
              shortest         = std::min(shortest,
                                  std::max({std::abs(a[0] - b[0]),
                                                    std::abs(a[1] - b[1]),
                                                    std::abs(a[2] - b[2])}));
            }
          sizes.emplace_back(shortest, cell->center());
          for (const auto v : cell->vertex_indices())
            for (unsigned int d = 0; d < 3; ++d)
              {
                lo[d] = std::min(lo[d], cell->vertex(v)[d]);
                hi[d] = std::max(hi[d], cell->vertex(v)[d]);
              }
        }
    report.inverted            = Utilities::MPI::sum(inverted, comm);
    report.degenerate          = Utilities::MPI::sum(degenerate, comm);
    report.min_scaled_jacobian = Utilities::MPI::min(worst, comm);
    // the worst cell, the same on any number of ranks: among the cells within
    // round-off of the smallest value, the one whose centre is first in x, y, z
    const auto first = [](const Point<3> &a, const Point<3> &b) {
      return std::lexicographical_compare(&a[0], &a[0] + 3, &b[0], &b[0] + 3);
    };
    const auto locate = [&](const std::vector<std::pair<double, Point<3>>> &v,
                            const double smallest,
                            const double within) {
      bool     have = false;
      Point<3> mine;
      for (const auto &x : v)
        if (x.first <= smallest + within && (!have || first(x.second, mine)))
          {
            mine = x.second;
            have = true;
          }
      bool     found = false;
      Point<3> where;
      for (const auto &candidate :
           Utilities::MPI::all_gather(comm, std::make_pair(have, mine)))
        if (candidate.first && (!found || first(candidate.second, where)))
          {
            where = candidate.second;
            found = true;
          }
      return where;
    };
    report.worst = locate(values, report.min_scaled_jacobian, 1e-12);
    // the thinnest cell against the body's extent
    double extent = 0, h_min = std::numeric_limits<double>::max();
    for (unsigned int d = 0; d < 3; ++d)
      extent = std::max(extent,
                        Utilities::MPI::max(hi[d], comm) -
                          Utilities::MPI::min(lo[d], comm));
    for (const auto &x : sizes)
      h_min = std::min(h_min, x.first);
    h_min = Utilities::MPI::min(h_min, comm);
    if (extent > 0 && h_min < extent)
      {
        report.thinnest    = h_min / extent;
        report.thinnest_at = locate(sizes, h_min, 1e-12 * h_min);
      }
    if (report.inverted > 0 || report.degenerate > 0)
      {
        std::ostringstream o;
        o << "Body '" << name << "': ";
        if (report.inverted > 0)
          o << "the mesh has inverted or tangled cells (the Jacobian of the geometry is zero "
               "or negative at quadrature points or corners of "
            << report.inverted << " cell" << (report.inverted > 1 ? "s" : "")
            << ")";
        else
          o << "the mesh has degenerate cells (scaled Jacobian below 1e-6: collapsed edges "
               "or faces, in "
            << report.degenerate << " cell"
            << (report.degenerate > 1 ? "s" : "") << ")";
        o << "; the worst cell (scaled Jacobian "
          << num(report.min_scaled_jacobian, 3) << ") has its centre at "
          << vec(report.worst)
          << ". Its stiffness would be meaningless and the solver would fail. Check the node "
             "order and positions of these cells in the mesher (in gmsh: "
             "'Mesh.QualityType', 'Plugin(AnalyseMeshQuality)').";
        throw InputError(o.str());
      }
    return report;
  }

  void
  require_boundary_ids(const std::vector<types::boundary_id> &ids,
                       const std::vector<types::boundary_id> &named,
                       const std::string                     &subject,
                       const std::string                     &fix)
  {
    for (const auto id : named)
      if (std::find(ids.begin(), ids.end(), id) == ids.end())
        {
          std::string have;
          for (const auto i : ids)
            have += (have.empty() ? "" : ", ") + std::to_string(i);
          throw InputError(subject + " no boundary id " + std::to_string(id) +
                           "; its boundary ids are " + have + ". " + fix);
        }
  }
} // namespace meshtie
