/**
 * The geometry of segment-based mortar integration, apart from the algebra:
 * the reference frame of a hexahedron's face, the isoparametric position and
 * Jacobian of a cell, polygons in a plane (signed area, Sutherland-Hodgman
 * clipping), whether a face is a parallelogram, the plane tangent to a slave
 * face with the outlines of faces in it and the Newton inversion back to the
 * slave face's reference coordinates, the affine map of a master face that
 * is a parallelogram, and the quadrature rule of one overlap polygon. The
 * integrator (mortar.h) builds on these; each is tested alone in
 * tests/unit/.
 */
#ifndef meshtie_ties_mortar_geometry_h
#define meshtie_ties_mortar_geometry_h

#include <deal.II/base/point.h>
#include <deal.II/base/tensor.h>

#include <deal.II/fe/fe_q.h>

#include <meshtie/ties/master_surface.h>
#include <meshtie/ties/shape_evaluator.h>

#include <array>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  /** A point of a plane (or of a face's reference square). */
  using Point2 = std::array<double, 2>;

  /** Free reference directions a0, a1 of face @p f of the unit cell and the
   * fixed one d (at v). */
  struct FaceFrame
  {
    unsigned int a0, a1, d;
    double       v;
    explicit FaceFrame(const unsigned int f);
    /** |dx/ds x dx/dt|: the surface element of the face, from the cell
     * Jacobian. */
    double
    area_element(const Tensor<2, 3> &jac) const;
    /** The point of the unit cell at face coordinates (s, t). */
    Point<3>
    unit(const double s, const double t) const;
  };

  /**
   * Position @p x (relative to @p origin) and Jacobian @p jac of a cell's
   * isoparametric geometry (support points @p X) at @p xi; the shape
   * function values are left in @p phi_values.
   */
  void
  evaluate_geometry(const ShapeEvaluator        &ev,
                    const std::vector<Point<3>> &X,
                    const Point<3>              &origin,
                    const Point<3>              &xi,
                    Tensor<1, 3>                &x,
                    Tensor<2, 3>                &jac,
                    std::vector<double>         &phi_values);

  /** Signed area of a polygon (positive if counter-clockwise). */
  double
  signed_area(const std::vector<Point2> &p);

  /** Sutherland-Hodgman: @p subject clipped by the convex, counter-clockwise @p
   * clip. */
  std::vector<Point2>
  clip_polygon(const std::vector<Point2> &subject,
               const std::vector<Point2> &clip);

  /**
   * Whether face @p f of a cell is a parallelogram, its support points
   * (@p on_face, cell-local indices of @p fe) where the affine map of its
   * corners puts them (to 1e-10 of its diameter, or the round-off of its
   * coordinates if that is larger: a scene far from the origin).
   */
  bool
  is_affine_face(const FE_Q<3>                   &fe,
                 const MasterFace                &f,
                 const std::vector<unsigned int> &on_face);

  /**
   * The plane tangent to a slave face at its centre (@p slave.center is the
   * origin of all positions, so that round-off does not depend on where the
   * scene sits): plane coordinates of points, outlines of faces projected
   * into it, and the inverse map from the plane to the slave face's
   * reference coordinates (affine for a parallelogram, Newton otherwise).
   */
  class SlaveFacePlane
  {
  public:
    /**
     * @p fe, @p on_face: the slave cell's element and its face's nodes;
     * @p affine: whether the face is a parallelogram (is_affine_face()).
     */
    SlaveFacePlane(const ShapeEvaluator            &ev,
                   const FE_Q<3>                   &fe,
                   const MasterFace                &slave,
                   const std::vector<unsigned int> &on_face,
                   const bool                       affine);

    /** Plane coordinates of a position relative to the origin. */
    Point2
    to_plane(const Tensor<1, 3> &x) const
    {
      return {{(x - xc) * t1, (x - xc) * t2}};
    }

    /**
     * The outline of face @p face_no of a cell (evaluator @p ev, support
     * points @p X) in plane coordinates, @p n_sub straight pieces per edge,
     * counter-clockwise.
     */
    std::vector<Point2>
    outline(const ShapeEvaluator        &ev,
            const std::vector<Point<3>> &X,
            const unsigned int           face_no,
            const unsigned int           n_sub) const;

    /** Slave reference coordinates (s, t) of a point of the plane, clamped to
     * the face. */
    Point2
    to_reference(const Point2 &p) const;

    /**
     * Whether the reference directions of an affine master face (corner
     * edges @p e1, @p e2, inverse metric @p ginv) follow those of this
     * (affine) slave face: each master coordinate depends on one slave
     * coordinate only.
     */
    bool
    aligned(const Tensor<1, 3> &e1,
            const Tensor<1, 3> &e2,
            const double (&ginv)[2][2]) const;

    /** The slave face's own evaluator, frame and origin. */
    const ShapeEvaluator        &ev;
    const std::vector<Point<3>> &points;
    const FaceFrame              frame;
    const Point<3>               origin;
    const bool                   affine;
    /** Centre of the face (relative to the origin), tangents and unit normal of
     * the plane. */
    Tensor<1, 3> xc, t1, t2, n0;

  private:
    /** Affine faces: the plane position of the corner (0, 0) and the plane
     * images of the corner edges. */
    Point2 p00 = {{0, 0}}, q1 = {{0, 0}}, q2 = {{0, 0}};
    /** Affine faces: the corner edges. */
    Tensor<1, 3>                s1, s2;
    mutable std::vector<double> phis;
  };

  /**
   * A master face that faces a slave face, with the affine map of its
   * corners if it is a parallelogram: x_p = c00 + s e1 + t e2 (positions
   * relative to the slave's origin), so that no Newton iteration is needed.
   */
  struct AffineFaceMap
  {
    unsigned int mi;
    bool         affine;
    Tensor<1, 3> c00, e1, e2;
    double       ginv[2][2];

    /** Reference coordinates (s, t) of @p x on the face; returns x - x_p. */
    Tensor<1, 3>
    locate(const Tensor<1, 3> &x, double &sm, double &tm) const
    {
      const Tensor<1, 3> d  = x - c00;
      const double       b1 = e1 * d, b2 = e2 * d;
      sm = ginv[0][0] * b1 + ginv[0][1] * b2;
      tm = ginv[1][0] * b1 + ginv[1][1] * b2;
      return d - sm * e1 - tm * e2;
    }
  };

  /**
   * The map of master face @p mi (element @p fe, face nodes @p on_face)
   * relative to @p origin; @p normal gets its outward unit normal if it is
   * a parallelogram.
   */
  AffineFaceMap
  make_affine_face_map(const unsigned int               mi,
                       const FE_Q<3>                   &fe,
                       const MasterFace                &mf,
                       const std::vector<unsigned int> &on_face,
                       const Point<3>                  &origin,
                       Tensor<1, 3>                    &normal);

  /**
   * The quadrature rule (s, t, weight of the reference measure) of an
   * overlap polygon @p ref (counter-clockwise) in the slave face's
   * reference coordinates, for faces of degree up to @p pmax. Where
   * @p aligned (both faces parallelograms whose reference directions follow
   * each other) and the overlap is a rectangle, a tensor Gauss rule of
   * max(p) + 1 points per direction; otherwise a collapsed Gauss rule on a
   * fan of triangles from the centroid, 2 pmax + 1 points (2 pmax + 3 if
   * not @p exact: a face is curved or distorted).
   */
  void
  overlap_rule(const std::vector<Point2>          &ref,
               const unsigned int                  pmax,
               const bool                          exact,
               const bool                          aligned,
               std::vector<std::array<double, 3>> &rule);
} // namespace meshtie

#endif
