// The geometry of segment-based mortar integration (ties/mortar_geometry.h):
// polygon area and clipping, the overlap rule's exactness on monomials, the
// face frames, the parallelogram test and the inverse map of the tangent plane.

#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_q.h>

#include <meshtie/ties/mortar_geometry.h>

#include <cmath>
#include <iomanip>
#include <sstream>

#include "check.h"

using namespace meshtie;

namespace
{
  // int over the polygon of s^a t^b by Green's theorem, edge by edge with a
  // 1D Gauss rule exact for the degree
  double
  exact_moment(const std::vector<Point2> &poly,
               const unsigned int         a,
               const unsigned int         b)
  {
    const QGauss<1> g(a + b + 2);
    double          sum = 0;
    for (unsigned int e = 0; e < poly.size(); ++e)
      {
        const Point2 &P = poly[e], &Q = poly[(e + 1) % poly.size()];
        for (unsigned int q = 0; q < g.size(); ++q)
          {
            const double u = g.point(q)[0];
            const double s = P[0] + u * (Q[0] - P[0]),
                         t = P[1] + u * (Q[1] - P[1]);
            sum +=
              g.weight(q) * std::pow(s, a + 1) * std::pow(t, b) * (Q[1] - P[1]);
          }
      }
    return sum / (a + 1);
  }

  double
  rule_moment(const std::vector<std::array<double, 3>> &rule,
              const unsigned int                        a,
              const unsigned int                        b)
  {
    double sum = 0;
    for (const auto &q : rule)
      sum += q[2] * std::pow(q[0], a) * std::pow(q[1], b);
    return sum;
  }

  std::string
  str(const double x)
  {
    std::ostringstream o;
    o << std::setprecision(6) << x;
    return o.str();
  }
} // namespace

int
main()
{
  const std::vector<Point2> square = {{{0, 0}}, {{1, 0}}, {{1, 1}}, {{0, 1}}};
  unit::check(signed_area(square) == 1., "area of the unit square is 1");
  std::vector<Point2> reversed(square.rbegin(), square.rend());
  unit::check(signed_area(reversed) == -1., "a clockwise square has area -1");

  // clipping
  const std::vector<Point2> shifted = {{{0.5, 0.5}},
                                       {{1.5, 0.5}},
                                       {{1.5, 1.5}},
                                       {{0.5, 1.5}}};
  const auto                quarter = clip_polygon(shifted, square);
  unit::check(quarter.size() == 4 &&
                unit::near(signed_area(quarter), 0.25, 1e-15),
              "two unit squares offset by (0.5, 0.5) overlap in 0.25 (" +
                str(signed_area(quarter)) + ")");
  const std::vector<Point2> inside = {{{0.2, 0.2}}, {{0.7, 0.3}}, {{0.4, 0.8}}};
  unit::check(unit::near(signed_area(clip_polygon(inside, square)),
                         signed_area(inside),
                         1e-15),
              "a triangle inside the square is unchanged");
  const std::vector<Point2> far  = {{{2, 2}}, {{3, 2}}, {{3, 3}}};
  const auto                none = clip_polygon(far, square);
  unit::check(none.size() < 3 || std::abs(signed_area(none)) < 1e-15,
              "disjoint polygons do not overlap");
  // the square turned by 45 degrees about its centre cuts it in a regular
  // octagon of area 2 (sqrt(2) - 1)
  std::vector<Point2> diamond;
  for (unsigned int k = 0; k < 4; ++k)
    {
      const double phi = k * numbers::PI / 2;
      diamond.push_back({{0.5 + std::sqrt(0.5) * std::cos(phi),
                          0.5 + std::sqrt(0.5) * std::sin(phi)}});
    }
  const auto octagon = clip_polygon(diamond, square);
  unit::check(
    octagon.size() == 8 &&
      unit::near(signed_area(octagon), 2 * (std::sqrt(2.) - 1), 1e-14),
    "the square turned by 45 degrees cuts the square in an octagon of area 2 (sqrt(2) - 1)");

  // the overlap rule integrates s^a t^b exactly up to degree 4 pmax + 1 (fan
  // rule)
  for (const unsigned int pmax : {1u, 2u, 4u})
    {
      std::vector<std::array<double, 3>> rule;
      overlap_rule(octagon, pmax, true, false, rule);
      double worst = 0;
      for (unsigned int a = 0; a <= 2 * pmax; ++a)
        for (unsigned int b = 0; a + b <= 4 * pmax; ++b)
          worst = std::max(worst,
                           std::abs(rule_moment(rule, a, b) -
                                    exact_moment(octagon, a, b)));
      unit::check(
        worst < 1e-14,
        "fan rule, pmax = " + std::to_string(pmax) +
          ": every monomial s^a t^b (a <= 2 pmax, a + b <= 4 pmax) exact (worst " +
          (worst < 1e-14 ? std::string("below 1e-14") : str(worst)) + ")");
    }
  // a rectangle with aligned faces: tensor rule of (pmax + 1)^2 points
  {
    const std::vector<Point2>          rect = {{{0.25, 0.1}},
                                               {{0.75, 0.1}},
                                               {{0.75, 0.6}},
                                               {{0.25, 0.6}}};
    std::vector<std::array<double, 3>> rule;
    overlap_rule(rect, 3, true, true, rule);
    double worst = 0;
    for (unsigned int a = 0; a <= 7; ++a)
      for (unsigned int b = 0; b <= 7; ++b)
        worst = std::max(worst,
                         std::abs(rule_moment(rule, a, b) -
                                  exact_moment(rect, a, b)));
    unit::check(
      rule.size() == 16 && worst < 1e-15,
      "aligned rectangle, pmax = 3: 16 points, s^a t^b exact for a, b <= 7");
    overlap_rule(rect, 3, true, false, rule);
    unit::check(rule.size() > 16,
                "the same rectangle, not aligned: the fan rule");
  }

  // face frames: unit(s, t) lies on face f
  bool frames_ok = true;
  for (unsigned int f = 0; f < 6; ++f)
    {
      const FaceFrame fr(f);
      const Point<3>  xi = fr.unit(0.3, 0.7);
      frames_ok = frames_ok && xi[f / 2] == f % 2 && xi[fr.a0] == 0.3 &&
                  xi[fr.a1] == 0.7 && fr.a0 != fr.d && fr.a1 != fr.d &&
                  fr.a0 < fr.a1;
    }
  unit::check(frames_ok, "face frames of the six faces");

  // a cell of degree 2: a parallelepiped (affine), near the origin and far
  // from it, then with one face node moved
  const unsigned int        p = 2;
  const FE_Q<3>             fe(QGaussLobatto<1>(p + 1));
  const ShapeEvaluator      ev(p);
  const Tensor<2, 3>        A({{2., 0.5, 0.}, {0., 1., 0.2}, {0.1, 0., 0.5}});
  std::vector<unsigned int> on_face;
  for (unsigned int k = 0; k < fe.n_dofs_per_cell(); ++k)
    if (fe.has_support_on_face(k, 5))
      on_face.push_back(k);
  unit::check(on_face.size() == 9, "9 nodes on a face of degree 2");
  auto make_face = [&](const Tensor<1, 3> &c0) {
    MasterFace face;
    face.degree  = p;
    face.face_no = 5; // z = 1
    for (const auto &u : fe.get_unit_support_points())
      face.points.push_back(Point<3>(c0 + A * Tensor<1, 3>(u)));
    face.center   = Point<3>(c0 + A * Tensor<1, 3>({0.5, 0.5, 1.}));
    face.diameter = 2.5;
    return face;
  };
  // the plane's inverse map at the face's own nodes
  auto inverse_map_error = [&](const MasterFace &face) {
    const SlaveFacePlane plane(ev, fe, face, on_face, true);
    double               worst = 0;
    for (const auto k : on_face)
      {
        const Point<3> &u = fe.get_unit_support_points()[k];
        const Point2    st =
          plane.to_reference(plane.to_plane(face.points[k] - face.center));
        worst =
          std::max(worst, std::abs(st[0] - u[0]) + std::abs(st[1] - u[1]));
      }
    return worst;
  };
  const MasterFace face = make_face(Tensor<1, 3>({0.3, -0.2, 0.1}));
  unit::check(is_affine_face(fe, face, on_face),
              "a face of a parallelepiped is a parallelogram");
  unit::check(inverse_map_error(face) < 1e-14,
              "affine face: the plane's inverse map returns (s, t)");
  {
    const SlaveFacePlane plane(ev, fe, face, on_face, true);
    const auto           poly = plane.outline(ev, face.points, face.face_no, 1);
    const double         area = cross_product_3d(A * Tensor<1, 3>({1., 0, 0}),
                                         A * Tensor<1, 3>({0, 1., 0}))
                          .norm();
    unit::check(poly.size() == 4 && unit::near(signed_area(poly), area, 1e-14),
                "the outline of a flat face has the face's area (" +
                  str(signed_area(poly)) + ")");
  }
  // the same face 1e6 away: its coordinates carry round-off of 1e-10 of the
  // face, which must not make it a curved face
  const MasterFace far_face = make_face(Tensor<1, 3>({1e6, -2e6, 3e6}));
  unit::check(is_affine_face(fe, far_face, on_face),
              "the same face 3e6 from the origin is a parallelogram too");
  unit::check(
    inverse_map_error(far_face) < 1e-8,
    "and the inverse map is exact to the round-off of its coordinates");

  // curve the face: move its middle node out of the plane
  MasterFace curved = face;
  for (const auto k : on_face)
    {
      const Point<3> &u = fe.get_unit_support_points()[k];
      if (u[0] == 0.5 && u[1] == 0.5)
        curved.points[k] += Tensor<1, 3>({0., 0., 0.1});
    }
  unit::check(!is_affine_face(fe, curved, on_face),
              "a face with its middle node moved is not");
  {
    const SlaveFacePlane plane(ev, fe, curved, on_face, false);
    double               worst = 0;
    std::vector<double>  phi;
    for (const double s : {0.1, 0.5, 0.9})
      for (const double t : {0.2, 0.5, 0.8})
        {
          Tensor<1, 3> x;
          Tensor<2, 3> jac;
          evaluate_geometry(ev,
                            curved.points,
                            curved.center,
                            FaceFrame(5).unit(s, t),
                            x,
                            jac,
                            phi);
          const Point2 st = plane.to_reference(plane.to_plane(x));
          worst = std::max(worst, std::abs(st[0] - s) + std::abs(st[1] - t));
        }
    unit::check(worst < 1e-10, "curved face: Newton inverts the plane map");
  }
  return unit::finish();
}
