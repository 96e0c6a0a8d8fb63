/**
 * One part of the assembly: its own distributed hexahedral Triangulation,
 * spectral finite element (FE_Q on Gauss-Lobatto points, three components),
 * geometry mapping, DoFHandler and material. Generated meshes live on a
 * parallel::distributed::Triangulation (p4est); imported gmsh meshes on a
 * parallel::shared::Triangulation partitioned by METIS.
 */
#ifndef meshtie_scene_body_h
#define meshtie_scene_body_h

#include <deal.II/base/bounding_box.h>
#include <deal.II/base/index_set.h>

#include <deal.II/distributed/tria_base.h>

#include <deal.II/dofs/dof_handler.h>

#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/mapping_q.h>

#include <deal.II/grid/cell_id.h>

#include <deal.II/lac/la_parallel_vector.h>

#include <meshtie/scene/body_parameters.h>
#include <meshtie/scene/gmsh_high_order.h>
#include <meshtie/scene/material_parameters.h>
#include <meshtie/scene/memory_estimate.h>
#include <meshtie/scene/mesh_check.h>

#include <memory>

namespace meshtie
{
  using namespace dealii;

  /**
   * One step of adaptive refinement (the target-accuracy mode), replayed on
   * every rebuild of the body: the cells to split, by CellId (valid on the
   * mesh the earlier steps left).
   */
  struct AdaptiveStep
  {
    std::vector<CellId> refine;
  };

  class Body
  {
  public:
    /**
     * Build the mesh (with @p extra_refinements global refinements on top of
     * the body's own, then the steps of @p adaptive), the finite element and
     * the mapping. DoFs are not yet distributed.
     */
    Body(const BodyParameters            &parameters,
         const MaterialParameters        &material,
         const unsigned int               index,
         const unsigned int               extra_refinements,
         const MemoryBudget              &budget,
         const MPI_Comm                   comm,
         const std::vector<AdaptiveStep> &adaptive = {});

    /** Distribute DoFs, numbered so that the three components of a node are
     * consecutive. */
    void
    distribute_dofs();

    /**
     * The degree of the geometry mapping: 'Mapping degree', or isoparametric,
     * at least 2 on a second-order gmsh mesh.
     */
    unsigned int
    mapping_degree() const;
    /** The curved elements' name ("hex27", "hex20") if the mesh has any, else
     * "". */
    std::string
    curved_elements() const
    {
      return high_order.empty() ? "" : high_order.element_name();
    }

    /** Boundary ids present anywhere in the mesh (all ranks). */
    std::vector<types::boundary_id>
    boundary_ids() const;

    /**
     * The body's warnings, one line each (empty if none): badly shaped or
     * extremely thin cells, a nearly incompressible material with
     * displacement elements (locking), the mixed formulation at p = 1 (not
     * inf-sup stable). What costs accuracy or solver speed without being
     * wrong (source/scene/body_warnings.cc).
     */
    std::string
    warnings() const;

    /** Number of active cells over all ranks. */
    types::global_cell_index
    n_cells() const;

    const BodyParameters     parameters;
    const MaterialParameters material;
    /** Position of this body in the list 'Bodies'. */
    const unsigned int index;

    std::unique_ptr<parallel::TriangulationBase<3>> triangulation;
    const FESystem<3>                               fe;
    /** The scalar base element (for shape functions shared by the components).
     */
    const FiniteElement<3> &scalar_fe;
    /** The geometry mapping (MappingQ, or MappingQEulerian after
     * adjust_slave_nodes()). */
    const Mapping<3> &
    mapping() const
    {
      return *mapping_ptr;
    }

    /**
     * Move nodes by @p shift (a ghosted vector on dof_handler, zero except at
     * moved nodes): from now on the geometry is MappingQEulerian of the
     * polynomial degree on top of the body's mapping degree geometry.
     */
    void
    move_nodes(const LinearAlgebra::distributed::Vector<double> &shift);
    /** Volume of the body on its geometry. Collective. */
    double
    volume(const MPI_Comm comm) const;
    /** Area of the boundary faces with ids in @p ids, on the body's geometry.
     * Collective. */
    double
                  boundary_area(const std::vector<types::boundary_id> &ids,
                                const MPI_Comm                         comm) const;
    DoFHandler<3> dof_handler;
    IndexSet      locally_owned_dofs;
    IndexSet      locally_relevant_dofs;

    /** Bounding box of the whole body (all ranks). */
    BoundingBox<3> bounding_box;
    /** Connected pieces of the mesh (cells sharing vertices), and the piece of
     * each coarse cell. */
    unsigned int              n_pieces = 1;
    std::vector<unsigned int> piece_of_coarse_cell;
    /** Mean of the coarse cell centres of each piece (to name a piece in
     * messages). */
    std::vector<Point<3>> piece_centres;
    /** The piece of each DoF this rank owns (in the order of
     * locally_owned_dofs). */
    std::vector<unsigned int> piece_of_owned_dof;
    /** The piece of @p cell (of its coarse ancestor). */
    unsigned int
    piece(const Triangulation<3>::cell_iterator &cell) const;
    /** The cells of the refined mesh, estimated before it is built
     * (memory_estimate.h). */
    double estimated_cells = 0;
    /** The geometry check of the cells (scaled Jacobians). */
    CellGeometryReport geometry;

  private:
    std::unique_ptr<Mapping<3>>                mapping_ptr;
    LinearAlgebra::distributed::Vector<double> node_shift;

    void
    create_coarse_mesh(Triangulation<3> &coarse);
    /** The coarse mesh of a gmsh file: the body's physical volume (cut out
     * of one mesh of the file that the bodies share), its second-order
     * geometry. */
    void
    read_gmsh_mesh(Triangulation<3> &coarse);
    /** Second-order gmsh geometry: vertices and MappingQCache from the file's
     * nodes. */
    void
    curve_cells();
    /** The curved geometry of a second-order gmsh file (empty otherwise). */
    HighOrderGeometry high_order;
    /** The cells of physical volume @p volume of @p whole, as the mesh @p part.
     */
    void
    select_volume(const Triangulation<3>  &whole,
                  const types::material_id volume,
                  Triangulation<3>        &part) const;
    void
    attach_manifolds();
    /** 'Local refinement': the cells at the named boundaries, level by level.
     */
    void
    refine_toward_boundaries();
    /** The steps of adaptive refinement, in order (see AdaptiveStep). */
    void
    refine_adaptively(const std::vector<AdaptiveStep> &steps);
    void
    distort(const double fraction);

    const MPI_Comm comm;
  };
} // namespace meshtie

#endif
