#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/scene/transform.h>

#include <cmath>

namespace meshtie
{
  namespace
  {
    Tensor<1, 3>
    parse_vector(const std::string &s)
    {
      const auto v =
        Utilities::string_to_double(Utilities::split_string_list(s));
      return Tensor<1, 3>({v[0], v[1], v[2]});
    }

    /** Rotation by @p degrees about the unit vector @p k (Rodrigues). */
    Tensor<2, 3>
    axis_rotation(const Tensor<1, 3> &k, const double degrees)
    {
      const double c = std::cos(degrees * numbers::PI / 180.);
      const double s = std::sin(degrees * numbers::PI / 180.);
      Tensor<2, 3> r;
      for (unsigned int i = 0; i < 3; ++i)
        for (unsigned int j = 0; j < 3; ++j)
          r[i][j] = (i == j ? c : 0.) + (1 - c) * k[i] * k[j];
      r[0][1] -= s * k[2];
      r[0][2] += s * k[1];
      r[1][0] += s * k[2];
      r[1][2] -= s * k[0];
      r[2][0] -= s * k[1];
      r[2][1] += s * k[0];
      return r;
    }
  } // namespace

  void
  TransformParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Transform");
    prm.declare_entry(
      "Scale",
      "1",
      Patterns::Double(0),
      "Factor applied first to every coordinate of the mesh as "
      "generated or read (for example 1e-3 for a mesh in mm in a "
      "scene in m). Must be positive.");
    prm.declare_entry(
      "Rotation centre",
      "0, 0, 0",
      Patterns::List(Patterns::Double(), 3, 3),
      "Point the rotations turn about, in scene coordinates (after "
      "'Scale', before 'Shift').");
    prm.declare_entry("Rotation axis",
                      "0, 0, 1",
                      Patterns::List(Patterns::Double(), 3, 3),
                      "Axis (through 'Rotation centre') of the rotation by "
                      "'Rotation angle'. Need not be normalized.");
    prm.declare_entry("Rotation angle",
                      "0",
                      Patterns::Double(-360, 360),
                      "Rotation angle about 'Rotation axis', in degrees, "
                      "right-handed.");
    prm.declare_entry(
      "Euler angles",
      "0, 0, 0",
      Patterns::List(Patterns::Double(-360, 360), 3, 3),
      "Three angles (phi1, Phi, phi2) in degrees of a rotation about "
      "'Rotation centre', applied after the axis rotation: z-x'-z'' "
      "intrinsic (Bunge) convention, R = Rz(phi1) Rx(Phi) Rz(phi2).");
    prm.declare_entry("Shift",
                      "0, 0, 0",
                      Patterns::List(Patterns::Double(), 3, 3),
                      "Translation applied last, in units of length.");
    prm.leave_subsection();
  }

  void
  TransformParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Transform");
    scale          = prm.get_double("Scale");
    centre         = Point<3>(parse_vector(prm.get("Rotation centre")));
    rotation_axis  = parse_vector(prm.get("Rotation axis"));
    rotation_angle = prm.get_double("Rotation angle");
    euler_angles   = parse_vector(prm.get("Euler angles"));
    shift          = parse_vector(prm.get("Shift"));
    prm.leave_subsection();

    R = Tensor<2, 3>(unit_symmetric_tensor<3>());
    if (rotation_angle != 0 && rotation_axis.norm() > 0)
      R = axis_rotation(rotation_axis / rotation_axis.norm(), rotation_angle);
    if (euler_angles.norm() != 0)
      {
        const Tensor<1, 3> ex({1., 0., 0.}), ez({0., 0., 1.});
        R = axis_rotation(ez, euler_angles[0]) *
            axis_rotation(ex, euler_angles[1]) *
            axis_rotation(ez, euler_angles[2]) * R;
      }
  }

  void
  TransformParameters::check(const std::string &body) const
  {
    const std::string where = "Body '" + body + "', subsection Transform: ";
    MESHTIE_REQUIRE(rotation_angle == 0 || rotation_axis.norm() > 0,
                    where + "'Rotation axis' is the zero vector but 'Rotation "
                            "angle' is not 0; give the axis direction.");
    MESHTIE_REQUIRE(std::isfinite(scale) && scale > 0,
                    where + "'Scale' is " + std::to_string(scale) +
                      ", expected a positive number.");
    for (unsigned int d = 0; d < 3; ++d)
      MESHTIE_REQUIRE(
        std::isfinite(shift[d]) && std::isfinite(centre[d]),
        where + "'Shift' and 'Rotation centre' must be finite numbers.");
  }

  bool
  TransformParameters::is_rotated() const
  {
    return (R - Tensor<2, 3>(unit_symmetric_tensor<3>())).norm() != 0;
  }

  bool
  TransformParameters::is_identity() const
  {
    return scale == 1 && !is_rotated() && shift.norm() == 0;
  }

  Tensor<1, 3>
  TransformParameters::rotate(const Tensor<1, 3> &v) const
  {
    return R * v;
  }

  Point<3>
  TransformParameters::apply(const Point<3> &p) const
  {
    const Tensor<1, 3> x = scale * p - centre;
    return Point<3>(centre + R * x + shift);
  }

  Point<3>
  TransformParameters::inverse(const Point<3> &x) const
  {
    const Tensor<1, 3> y = transpose(R) * (x - shift - centre);
    return Point<3>((centre + y) / scale);
  }
} // namespace meshtie
