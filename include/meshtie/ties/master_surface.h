/**
 * The master side of the ties: boundary faces of master bodies near a slave
 * body, replicated on every rank (so that slave nodes find their master face
 * whatever rank owns it), indexed by an R-tree of face bounding boxes, and
 * the closest-point projection onto a curved face by Newton's method
 * (Kukushkin et al. 2019, eqs. 6-7).
 *
 * A face is described by its cell: the real positions of all (p+1)^3
 * Gauss-Lobatto support points of the cell (taken through the body's
 * mapping, so curved geometry is followed) and the global DoF indices of the
 * cell. The geometry x(xi) = sum_k phi_k(xi) X_k is the isoparametric
 * interpolant of degree p, the same space as the displacement.
 */
#ifndef meshtie_ties_master_surface_h
#define meshtie_ties_master_surface_h

#include <deal.II/base/bounding_box.h>

#include <deal.II/fe/fe_q.h>

#include <deal.II/numerics/rtree.h>

#include <meshtie/scene/body.h>
#include <meshtie/scene/dof_map.h>
#include <meshtie/ties/shape_evaluator.h>

#include <array>
#include <functional>
#include <map>
#include <memory>

namespace meshtie
{
  using namespace dealii;

  /** Whether two boxes share at least one point. */
  inline bool
  boxes_overlap(const BoundingBox<3> &a, const BoundingBox<3> &b)
  {
    for (unsigned int d = 0; d < 3; ++d)
      if (a.get_boundary_points().second[d] <
            b.get_boundary_points().first[d] ||
          b.get_boundary_points().second[d] < a.get_boundary_points().first[d])
        return false;
    return true;
  }

  /** One boundary face of a master body, with the data of its cell. */
  struct MasterFace
  {
    unsigned int body = 0;
    /** The connected piece of the master body the face's cell belongs to. */
    unsigned int piece   = 0;
    unsigned int degree  = 1;
    unsigned int face_no = 0;
    /** Real positions of the cell's scalar support points. */
    std::vector<Point<3>> points;
    /** Global DoF indices: dofs[c * n + k] is component c at support point k.
     */
    std::vector<types::global_dof_index> dofs;
    Point<3>                             center;
    double                               diameter = 0;
    /**
     * The cell's CellId (binary form): with face_no a key of the face that
     * neither the partition nor a rigid motion of the scene changes (the
     * tie-break between equally close faces).
     */
    std::array<unsigned int, 4> cell_id{};

    /** Ordered by the cell's id, then the face number. */
    bool
    before(const MasterFace &other) const
    {
      return cell_id != other.cell_id ? cell_id < other.cell_id :
                                        face_no < other.face_no;
    }

    template <class Archive>
    void
    serialize(Archive &ar, const unsigned int)
    {
      ar &body &piece &degree &face_no &points &dofs &center &diameter &cell_id;
    }
  };

  /** The result of projecting a point onto a master face. */
  struct Projection
  {
    bool converged = false;
    /** Inside the face within the tolerance of the reference coordinates. */
    bool inside = false;
    /** Reference coordinates in the master cell. */
    Point<3> unit;
    /** The projected point x_p and the outward master normal there. */
    Point<3>     point;
    Tensor<1, 3> normal;
    double       distance = 0;
    /** Scalar shape functions and their real gradients at the projection. */
    std::vector<double>       values;
    std::vector<Tensor<1, 3>> gradients;
  };

  /** The region of a rank where it needs master faces (none if empty). */
  struct RankRegion
  {
    bool           empty = true;
    BoundingBox<3> box;
  };

  /** Every rank's region, from each rank's own (collective; 7 numbers per
   * rank).
   */
  std::vector<RankRegion>
  all_gather_regions(const RankRegion &mine, const MPI_Comm comm);

  class MasterSurface
  {
  public:
    /**
     * Collect the boundary faces of body @p master that this rank needs: each
     * rank sends its own faces to the ranks whose region (@p regions, one per
     * rank, from all_gather_regions(); an empty one: none) the face's bounding
     * box meets, and receives the faces others send it, in the order of the
     * sending ranks. No rank gathers the whole surface. Collective.
     */
    void
    add_faces(const Body                                    &master,
              const GlobalDoFMap                            &dof_map,
              const std::vector<RankRegion>                 &regions,
              const std::function<bool(types::boundary_id)> &on_surface,
              const MPI_Comm                                 comm);

    /**
     * Cheap test before a projection: can @p x project inside face @p fi
     * (within @p inside_tolerance of its reference square) at a distance of at
     * most @p reach? Uses the face's oriented box, so that long thin faces
     * are not all candidates of every point near them (their axis-parallel
     * boxes grown by a gap relative to the face diameter overlap by dozens).
     */
    bool
    may_project(const unsigned int fi,
                const Point<3>    &x,
                const double       reach,
                const double       inside_tolerance) const;

    /** Build the R-tree after all add_faces() calls. */
    void
    build_index();

    /** Faces of body @p master whose box, grown by @p radius, contains @p p. */
    std::vector<unsigned int>
    candidates(const Point<3>    &p,
               const double       radius,
               const unsigned int master) const;

    /**
     * Closest point to @p x on face @p f by safeguarded Newton iteration,
     * from @p start (reference coordinates in the cell) or, if null, from the
     * closest support point of the face.
     */
    Projection
    project(const MasterFace &f,
            const Point<3>   &x,
            const double      inside_tolerance,
            const Point<3>   *start = nullptr) const;

    /** Tensor-product shape function evaluation of degree @p degree. */
    const ShapeEvaluator &
    evaluator(const unsigned int degree) const;

    /** Evaluate the master displacement (components of @p values at dofs) at a
     * projection. */
    Tensor<1, 3>
    displacement(
      const MasterFace                                     &f,
      const Projection                                     &proj,
      const std::function<double(types::global_dof_index)> &value) const;

    /** The faces this rank holds: those near its own slave faces. */
    std::vector<MasterFace> faces;

    /** The master faces near any rank's slave faces, each counted once (all
     * ranks): what every rank held while the surface was gathered whole. */
    unsigned long long n_near = 0;

  private:
    const FE_Q<3> &
    fe(const unsigned int degree) const;

    mutable std::map<unsigned int, std::unique_ptr<FE_Q<3>>> fe_cache;
    mutable std::map<unsigned int, std::unique_ptr<ShapeEvaluator>>
                                                         evaluator_cache;
    std::vector<std::pair<BoundingBox<3>, unsigned int>> boxes;
    /** Per face: orthonormal axes (two along the face, the normal last) and
     * half extents. */
    struct OrientedBox
    {
      Tensor<1, 3> axis[3];
      double       half[3] = {0, 0, 0};
    };
    std::vector<OrientedBox>                       oriented_boxes;
    RTree<std::pair<BoundingBox<3>, unsigned int>> tree;
  };
} // namespace meshtie

#endif
