/**
 * Subsection `Body <name>/Transform`: where a body's mesh, as generated or
 * read, sits in the scene. Scale about the mesh origin, rotate about a centre
 * (an axis and angle, then three Euler angles), shift:
 *   x' = c + R (s x - c) + t,   R = R_euler R_axis.
 * The rotation is kept as a matrix; directions (manifold axes, exact
 * displacements given in the body's own frame) go through the same matrix.
 */
#ifndef meshtie_scene_transform_h
#define meshtie_scene_transform_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <string>

namespace meshtie
{
  using namespace dealii;

  struct TransformParameters
  {
    /** `Scale`: factor on every coordinate of the mesh (unit conversion). */
    double scale = 1;
    /** `Rotation centre`, in scene coordinates (after scaling). */
    Point<3> centre;
    /** `Rotation axis` and `Rotation angle` (degrees). */
    Tensor<1, 3> rotation_axis;
    double       rotation_angle = 0;
    /** `Euler angles` z-x'-z'' (intrinsic, degrees), applied after the axis
     * rotation. */
    Tensor<1, 3> euler_angles;
    /** `Shift`, applied last. */
    Tensor<1, 3> shift;

    static void
    declare_parameters(ParameterHandler &prm);
    void
    parse_parameters(ParameterHandler &prm);
    void
    check(const std::string &body) const;

    /** The mesh is moved at all. */
    bool
    is_identity() const;
    /** The mesh is rotated (R is not the identity). */
    bool
    is_rotated() const;

    /** The rotation matrix R. */
    const Tensor<2, 3> &
    rotation() const
    {
      return R;
    }
    /** Apply the transform to a point of the mesh as generated. */
    Point<3>
    apply(const Point<3> &p) const;
    /** The point of the mesh as generated that the transform takes to @p x. */
    Point<3>
    inverse(const Point<3> &x) const;
    /** Apply the rotation only (to a direction). */
    Tensor<1, 3>
    rotate(const Tensor<1, 3> &v) const;

  private:
    Tensor<2, 3> R = Tensor<2, 3>(unit_symmetric_tensor<3>());
  };
} // namespace meshtie

#endif
