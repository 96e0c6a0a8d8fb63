#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/distributed/shared_tria.h>
#include <deal.II/distributed/tria.h>

#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>

#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q_cache.h>
#include <deal.II/fe/mapping_q_eulerian.h>

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/body.h>
#include <meshtie/scene/memory_estimate.h>
#include <meshtie/scene/mesh_check.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "generated_meshes.h"

namespace meshtie
{
  namespace
  {
    /** A deterministic pseudo-random number in [-1, 1] from a point and a seed.
     */
    double
    hash_to_unit(const Point<3> &p, const unsigned int seed, const double h)
    {
      std::uint64_t x = 1469598103934665603ull + seed * 7919ull;
      for (unsigned int d = 0; d < 3; ++d)
        {
          const auto q =
            static_cast<std::int64_t>(std::llround(p[d] / h * 64.));
          x ^= static_cast<std::uint64_t>(q) + 0x9e3779b97f4a7c15ull +
               (x << 6) + (x >> 2);
          x *= 1099511628211ull;
        }
      x ^= x >> 33;
      x *= 0xff51afd7ed558ccdull;
      x ^= x >> 33;
      return 2. * (static_cast<double>(x % 1000003ull) / 1000002.) - 1.;
    }
  } // namespace

  Body::Body(const BodyParameters            &parameters_,
             const MaterialParameters        &material_,
             const unsigned int               index_,
             const unsigned int               extra_refinements,
             const MemoryBudget              &budget,
             const MPI_Comm                   comm_,
             const std::vector<AdaptiveStep> &adaptive)
    : parameters(parameters_)
    , material(material_)
    , index(index_)
    , fe(FE_Q<3>(QGaussLobatto<1>(parameters_.fe_degree + 1)), 3)
    , scalar_fe(fe.base_element(0))
    , mapping_ptr(
        std::make_unique<MappingQ<3>>(parameters_.effective_mapping_degree()))
    , comm(comm_)
  {
    // what the refined mesh will cost, before it is built (a box's cells are
    // known from the parameters; other meshes once the coarse mesh is read)
    const double refinement =
      std::pow(8., parameters.mesh.global_refinements + extra_refinements);
    if (parameters.mesh.source == MeshParameters::Source::box)
      require_memory(parameters.name,
                     double(parameters.mesh.subdivisions[0]) *
                       parameters.mesh.subdivisions[1] *
                       parameters.mesh.subdivisions[2] * refinement,
                     parameters.fe_degree,
                     budget);
    Triangulation<3> coarse;
    create_coarse_mesh(coarse);
    require_memory(parameters.name,
                   coarse.n_active_cells() * refinement,
                   parameters.fe_degree,
                   budget);
    estimated_cells = coarse.n_active_cells() * refinement;
    piece_of_coarse_cell =
      coarse_mesh_pieces(coarse,
                         parameters.name,
                         parameters.mesh.source ==
                             MeshParameters::Source::gmsh ?
                           "gmsh file '" + parameters.mesh.file_name + "'" :
                           "generated");
    n_pieces = *std::max_element(piece_of_coarse_cell.begin(),
                                 piece_of_coarse_cell.end()) +
               1;

    if (parameters.mesh.source == MeshParameters::Source::gmsh)
      triangulation = std::make_unique<parallel::shared::Triangulation<3>>(
        comm,
        Triangulation<3>::none,
        true,
        parallel::shared::Triangulation<3>::partition_metis);
    else
      triangulation =
        std::make_unique<parallel::distributed::Triangulation<3>>(comm);
    triangulation->copy_triangulation(coarse);
    attach_manifolds();
    triangulation->refine_global(parameters.mesh.global_refinements +
                                 extra_refinements);
    refine_toward_boundaries();
    refine_adaptively(adaptive);
    if (parameters.mesh.distortion > 0)
      distort(parameters.mesh.distortion);
    if (!high_order.empty())
      curve_cells();
    piece_centres.assign(n_pieces, Point<3>());
    std::vector<unsigned int> cells_in_piece(n_pieces, 0);
    for (const auto &cell : triangulation->cell_iterators_on_level(0))
      {
        piece_centres[piece_of_coarse_cell[cell->index()]] += cell->center();
        cells_in_piece[piece_of_coarse_cell[cell->index()]] += 1;
      }
    for (unsigned int p = 0; p < n_pieces; ++p)
      piece_centres[p] /= std::max(1u, cells_in_piece[p]);
    geometry = check_cell_geometry(
      *triangulation, mapping(), mapping_degree(), parameters.name, comm);

    // Bounding box over all ranks
    Point<3> lo, hi;
    for (unsigned int d = 0; d < 3; ++d)
      {
        lo[d] = std::numeric_limits<double>::max();
        hi[d] = -std::numeric_limits<double>::max();
      }
    for (const auto &cell : triangulation->active_cell_iterators())
      if (cell->is_locally_owned())
        for (const auto v : cell->vertex_indices())
          for (unsigned int d = 0; d < 3; ++d)
            {
              lo[d] = std::min(lo[d], cell->vertex(v)[d]);
              hi[d] = std::max(hi[d], cell->vertex(v)[d]);
            }
    for (unsigned int d = 0; d < 3; ++d)
      {
        lo[d] = Utilities::MPI::min(lo[d], comm);
        hi[d] = Utilities::MPI::max(hi[d], comm);
      }
    bounding_box = BoundingBox<3>(std::make_pair(lo, hi));

    dof_handler.reinit(*triangulation);
  }

  double
  Body::boundary_area(const std::vector<types::boundary_id> &ids,
                      const MPI_Comm                         comm) const
  {
    const std::set<types::boundary_id> wanted(ids.begin(), ids.end());
    FEFaceValues<3>                    fv(mapping(),
                       fe,
                       QGauss<2>(parameters.fe_degree + 2),
                       update_JxW_values);
    double                             area = 0;
    for (const auto &cell : triangulation->active_cell_iterators())
      if (cell->is_locally_owned() && cell->at_boundary())
        for (const auto f : cell->face_indices())
          if (cell->face(f)->at_boundary() &&
              wanted.count(cell->face(f)->boundary_id()))
            {
              fv.reinit(cell, f);
              for (unsigned int q = 0; q < fv.n_quadrature_points; ++q)
                area += fv.JxW(q);
            }
    return Utilities::MPI::sum(area, comm);
  }

  double
  Body::volume(const MPI_Comm comm) const
  {
    FEValues<3> fv(mapping(),
                   fe,
                   QGauss<3>(mapping_degree() + 2),
                   update_JxW_values);
    double      v = 0;
    for (const auto &cell : triangulation->active_cell_iterators())
      if (cell->is_locally_owned())
        {
          fv.reinit(cell);
          for (unsigned int q = 0; q < fv.n_quadrature_points; ++q)
            v += fv.JxW(q);
        }
    return Utilities::MPI::sum(v, comm);
  }

  void
  Body::curve_cells()
  {
    MESHTIE_REQUIRE(
      parameters.mesh.distortion == 0,
      "Body '" + parameters.name +
        "': 'Distortion' (subsection Mesh) moves "
        "vertices of generated meshes; the gmsh file '" +
        parameters.mesh.file_name +
        "' has second-order elements, whose geometry is the file's. Set "
        "'Distortion = 0'.");
    // vertices made by refinement (midpoints of the trilinear cells) go to
    // the curved geometry, so that what uses vertices (bounding boxes,
    // candidate searches) sees the curved cells too
    std::vector<Point<3>> unit_vertices;
    for (const unsigned int v : GeometryInfo<3>::vertex_indices())
      unit_vertices.push_back(GeometryInfo<3>::unit_cell_vertex(v));
    for (const auto &cell : triangulation->active_cell_iterators())
      if (cell->level() > 0)
        {
          const auto x = high_order.positions(cell, unit_vertices);
          for (const unsigned int v : cell->vertex_indices())
            cell->vertex(v) = x[v];
        }
    // the mapping's support points: the Gauss-Lobatto points of its degree,
    // in MappingQ's (hierarchical) order, placed by the file's elements
    const unsigned int     degree = mapping_degree();
    const QGaussLobatto<3> gl(degree + 1);
    std::vector<Point<3>>  unit_points;
    for (const unsigned int i :
         FETools::hierarchic_to_lexicographic_numbering<3>(degree))
      unit_points.push_back(gl.point(i));
    auto cache = std::make_unique<MappingQCache<3>>(degree);
    cache->initialize(*triangulation,
                      [&](const Triangulation<3>::cell_iterator &cell) {
                        return high_order.positions(cell, unit_points);
                      });
    mapping_ptr = std::move(cache);
  }

  unsigned int
  Body::mapping_degree() const
  {
    // a second-order file's geometry is quadratic: isoparametric p = 1
    // would make it faceted again
    if (!high_order.empty() && parameters.mapping_degree == 0)
      return std::max(2u, parameters.fe_degree);
    return parameters.effective_mapping_degree();
  }

  void
  Body::create_coarse_mesh(Triangulation<3> &coarse)
  {
    const MeshParameters &m = parameters.mesh;
    switch (m.source)
      {
        case MeshParameters::Source::box:
          make_box(m, coarse);
          break;
        case MeshParameters::Source::cylinder:
          make_cylinder(m, coarse);
          break;
        case MeshParameters::Source::tube:
          make_tube(m, coarse);
          break;
        case MeshParameters::Source::gmsh:
          read_gmsh_mesh(coarse);
          break;
      }
    // cylinders and tubes graded along their axis
    if (!m.grading.empty() && (m.source == MeshParameters::Source::cylinder ||
                               m.source == MeshParameters::Source::tube))
      grade_along_axis(m, coarse);

    if (!parameters.transform.is_identity())
      {
        const TransformParameters t = parameters.transform;
        GridTools::transform([&t](const Point<3> &p) { return t.apply(p); },
                             coarse);
        high_order.transform([&t](const Point<3> &p) { return t.apply(p); });
      }
    // cells so far from the origin that double precision keeps fewer than
    // three digits of their size (a 'Shift' of 1e20 on cells of 0.1): the
    // geometry (manifolds, mapping, Jacobians) cannot be computed there
    double far = 0;
    for (const auto &v : coarse.get_vertices())
      far = std::max(far, v.norm());
    const double smallest = GridTools::minimal_cell_diameter(coarse);
    if (!(far <= 1e13 * smallest))
      throw InputError(
        "Body '" + parameters.name + "': its cells (the smallest " +
        num(smallest, 3) + " across) lie up to " + num(far, 3) +
        " from the origin, more than 1e13 times their size: double precision "
        "keeps fewer than three digits of a cell's corners there, and its "
        "geometry cannot be computed. Place the body nearer to the origin "
        "('Shift' in subsection 'Transform'), or give the scene in a unit that "
        "keeps its coordinates within 1e13 cell sizes.");
  }

  void
  Body::attach_manifolds()
  {
    const TransformParameters &t = parameters.transform;
    switch (parameters.mesh.source)
      {
        case MeshParameters::Source::cylinder:
          {
            triangulation->set_all_manifold_ids(1);
            triangulation->set_all_manifold_ids_on_boundary(0, 0);
            triangulation->set_manifold(
              0,
              CylindricalManifold<3>(t.rotate(Tensor<1, 3>({1., 0., 0.})),
                                     t.apply(Point<3>())));
            TransfiniteInterpolationManifold<3> tfi;
            tfi.initialize(*triangulation);
            triangulation->set_manifold(1, tfi);
            break;
          }
        case MeshParameters::Source::tube:
          triangulation->set_all_manifold_ids(0);
          triangulation->set_manifold(
            0,
            CylindricalManifold<3>(t.rotate(Tensor<1, 3>({0., 0., 1.})),
                                   t.apply(Point<3>())));
          break;
        default:
          break;
      }
  }

  void
  Body::refine_toward_boundaries()
  {
    const auto toward = parameters.mesh.refinement_toward();
    if (toward.empty())
      return;
    const auto ids = triangulation->get_boundary_ids();
    for (const auto &t : toward)
      MESHTIE_REQUIRE(
        std::find(ids.begin(), ids.end(), t.first) != ids.end(),
        "Body '" + parameters.name +
          "', subsection Mesh: 'Local refinement' "
          "names boundary id " +
          std::to_string(t.first) +
          ", which this mesh does not have; check the name or id of the "
          "boundary.");
    unsigned int levels = 0;
    for (const auto &t : toward)
      levels = std::max(levels, t.second);
    // a shared triangulation holds every cell on every rank: all mark the same
    const bool shared = dynamic_cast<parallel::shared::Triangulation<3> *>(
                          triangulation.get()) != nullptr;
    for (unsigned int level = 1; level <= levels; ++level)
      {
        for (const auto &cell : triangulation->active_cell_iterators())
          if (shared || cell->is_locally_owned())
            for (const auto face : cell->face_indices())
              if (cell->face(face)->at_boundary())
                for (const auto &t : toward)
                  if (t.second >= level &&
                      cell->face(face)->boundary_id() == t.first)
                    cell->set_refine_flag();
        triangulation->execute_coarsening_and_refinement();
      }
  }

  void
  Body::refine_adaptively(const std::vector<AdaptiveStep> &steps)
  {
    const bool shared = dynamic_cast<parallel::shared::Triangulation<3> *>(
                          triangulation.get()) != nullptr;
    for (const auto &step : steps)
      {
        const std::set<CellId> refine(step.refine.begin(), step.refine.end());
        for (const auto &cell : triangulation->active_cell_iterators())
          if ((shared || cell->is_locally_owned()) &&
              refine.count(cell->id()) > 0)
            cell->set_refine_flag();
        triangulation->execute_coarsening_and_refinement();
      }
  }

  void
  Body::distort(const double fraction)
  {
    double h = std::numeric_limits<double>::max();
    for (const auto &cell : triangulation->active_cell_iterators())
      if (cell->is_locally_owned())
        h = std::min(h, cell->minimum_vertex_distance());
    h = Utilities::MPI::min(h, comm);

    const bool is_box = parameters.mesh.source == MeshParameters::Source::box;
    std::vector<bool> on_boundary(triangulation->n_vertices(), false);
    std::vector<bool> moved(triangulation->n_vertices(), false);
    for (const auto &cell : triangulation->active_cell_iterators())
      if (!cell->is_artificial())
        for (const auto f : cell->face_indices())
          if (cell->face(f)->at_boundary())
            for (const auto v : cell->face(f)->vertex_indices())
              on_boundary[cell->face(f)->vertex_index(v)] = true;

    for (const auto &cell : triangulation->active_cell_iterators())
      if (!cell->is_artificial())
        for (const auto v : cell->vertex_indices())
          {
            const unsigned int vi = cell->vertex_index(v);
            if (moved[vi])
              continue;
            moved[vi]      = true;
            Point<3>    &x = cell->vertex(v);
            Tensor<1, 3> shift;
            for (unsigned int d = 0; d < 3; ++d)
              shift[d] = fraction * h / std::sqrt(3.) * hash_to_unit(x, d, h);
            if (on_boundary[vi])
              {
                if (!is_box || parameters.transform.is_rotated())
                  continue;
                // keep box boundary vertices on their (axis-parallel) faces
                const Point<3> a =
                  parameters.transform.apply(parameters.mesh.lower_corner);
                const Point<3> b =
                  parameters.transform.apply(parameters.mesh.upper_corner);
                for (unsigned int d = 0; d < 3; ++d)
                  if (std::abs(x[d] - a[d]) < 1e-10 * h ||
                      std::abs(x[d] - b[d]) < 1e-10 * h)
                    shift[d] = 0;
              }
            x += shift;
          }
  }

  void
  Body::distribute_dofs()
  {
    dof_handler.distribute_dofs(fe);
    DoFRenumbering::support_point_wise(dof_handler);
    locally_owned_dofs = dof_handler.locally_owned_dofs();
    DoFTools::extract_locally_relevant_dofs(dof_handler, locally_relevant_dofs);
    AssertThrow(locally_owned_dofs.is_contiguous(),
                ExcMessage("internal: the DoFs of body '" + parameters.name +
                           "' owned by one rank are not contiguous."));
    piece_of_owned_dof.assign(locally_owned_dofs.n_elements(), 0);
    if (n_pieces > 1)
      {
        std::vector<types::global_dof_index> indices(fe.n_dofs_per_cell());
        for (const auto &cell : dof_handler.active_cell_iterators())
          if (cell->is_locally_owned())
            {
              cell->get_dof_indices(indices);
              const unsigned int p = piece(cell);
              for (const auto i : indices)
                if (locally_owned_dofs.is_element(i))
                  piece_of_owned_dof[locally_owned_dofs.index_within_set(i)] =
                    p;
            }
      }
  }

  unsigned int
  Body::piece(const Triangulation<3>::cell_iterator &cell) const
  {
    auto c = cell;
    while (c->level() > 0)
      c = c->parent();
    return piece_of_coarse_cell[c->index()];
  }

  void
  Body::move_nodes(const LinearAlgebra::distributed::Vector<double> &shift)
  {
    node_shift = shift;
    node_shift.update_ghost_values();
    if (!high_order.empty())
      {
        // on top of the file's curved geometry (MappingQEulerian would
        // start from the trilinear cells)
        auto cache = std::make_unique<MappingQCache<3>>(
          std::max(parameters.fe_degree, mapping_degree()));
        cache->initialize(*mapping_ptr, dof_handler, node_shift, true);
        mapping_ptr = std::move(cache);
        return;
      }
    mapping_ptr = std::make_unique<
      MappingQEulerian<3, LinearAlgebra::distributed::Vector<double>>>(
      std::max(parameters.fe_degree, mapping_degree()),
      dof_handler,
      node_shift);
  }

  std::vector<types::boundary_id>
  Body::boundary_ids() const
  {
    return triangulation->get_boundary_ids();
  }

  types::global_cell_index
  Body::n_cells() const
  {
    return triangulation->n_global_active_cells();
  }
} // namespace meshtie
