#include <deal.II/base/quadrature_lib.h>

#include <meshtie/ties/mortar_geometry.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace meshtie
{
  FaceFrame::FaceFrame(const unsigned int f)
    : d(f / 2)
    , v(f % 2)
  {
    unsigned int n = 0, a[2];
    for (unsigned int e = 0; e < 3; ++e)
      if (e != d)
        a[n++] = e;
    a0 = a[0];
    a1 = a[1];
  }

  double
  FaceFrame::area_element(const Tensor<2, 3> &jac) const
  {
    Tensor<1, 3> ts, tt;
    for (unsigned int c = 0; c < 3; ++c)
      {
        ts[c] = jac[c][a0];
        tt[c] = jac[c][a1];
      }
    return cross_product_3d(ts, tt).norm();
  }

  Point<3>
  FaceFrame::unit(const double s, const double t) const
  {
    Point<3> xi;
    xi[a0] = s;
    xi[a1] = t;
    xi[d]  = v;
    return xi;
  }

  void
  evaluate_geometry(const ShapeEvaluator        &ev,
                    const std::vector<Point<3>> &X,
                    const Point<3>              &origin,
                    const Point<3>              &xi,
                    Tensor<1, 3>                &x,
                    Tensor<2, 3>                &jac,
                    std::vector<double>         &phi_values)
  {
    thread_local std::vector<Tensor<1, 3>> grads;
    ev.evaluate(xi, phi_values, &grads);
    x   = Tensor<1, 3>();
    jac = Tensor<2, 3>();
    for (unsigned int k = 0; k < X.size(); ++k)
      {
        const double        phi = phi_values[k];
        const Tensor<1, 3> &g   = grads[k];
        const Tensor<1, 3>  y   = X[k] - origin;
        x += phi * y;
        for (unsigned int i = 0; i < 3; ++i)
          for (unsigned int j = 0; j < 3; ++j)
            jac[i][j] += y[i] * g[j];
      }
  }

  double
  signed_area(const std::vector<Point2> &p)
  {
    double a = 0;
    for (unsigned int i = 0; i < p.size(); ++i)
      {
        const Point2 &u = p[i], &w = p[(i + 1) % p.size()];
        a += u[0] * w[1] - w[0] * u[1];
      }
    return 0.5 * a;
  }

  std::vector<Point2>
  clip_polygon(const std::vector<Point2> &subject,
               const std::vector<Point2> &clip)
  {
    std::vector<Point2> out = subject;
    for (unsigned int e = 0; e < clip.size() && !out.empty(); ++e)
      {
        const Point2 a = clip[e], b = clip[(e + 1) % clip.size()];
        auto         side = [&](const Point2 &p) {
          return (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        };
        std::vector<Point2> in;
        in.swap(out);
        for (unsigned int i = 0; i < in.size(); ++i)
          {
            const Point2 &p = in[i], &q = in[(i + 1) % in.size()];
            const double  sp = side(p), sq = side(q);
            if (sp >= 0)
              out.push_back(p);
            if ((sp >= 0) != (sq >= 0))
              {
                const double t = sp / (sp - sq);
                out.push_back(
                  {{p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])}});
              }
          }
      }
    return out;
  }

  namespace
  {
    /** The corners (0, 0), (1, 0), (0, 1) of a face (and (1, 1) if @p c11). */
    void
    face_corners(const FE_Q<3>                   &fe,
                 const MasterFace                &f,
                 const std::vector<unsigned int> &on_face,
                 const FaceFrame                 &fr,
                 Point<3>                        &c00,
                 Point<3>                        &c10,
                 Point<3>                        &c01,
                 Point<3>                        *c11)
    {
      const auto &unit = fe.get_unit_support_points();
      for (const auto k : on_face)
        {
          const double s = unit[k][fr.a0], t = unit[k][fr.a1];
          if (s == 0 && t == 0)
            c00 = f.points[k];
          else if (s == 1 && t == 0)
            c10 = f.points[k];
          else if (s == 0 && t == 1)
            c01 = f.points[k];
          else if (c11 != nullptr && s == 1 && t == 1)
            *c11 = f.points[k];
        }
    }
  } // namespace

  bool
  is_affine_face(const FE_Q<3>                   &fe,
                 const MasterFace                &f,
                 const std::vector<unsigned int> &on_face)
  {
    const FaceFrame fr(f.face_no);
    const auto     &unit = fe.get_unit_support_points();
    Point<3>        c00, c10, c01, c11;
    face_corners(fe, f, on_face, fr, c00, c10, c01, &c11);
    // 1e-10 of the face's size, and no less than the round-off of its
    // coordinates (a scene far from the origin stores its support points
    // to a few ulps of the position, not of the face)
    double x_max = 0;
    for (const auto k : on_face)
      for (unsigned int d = 0; d < 3; ++d)
        x_max = std::max(x_max, std::abs(f.points[k][d]));
    const double tol =
      1e-10 * f.diameter + 16 * std::numeric_limits<double>::epsilon() * x_max;
    if ((c00 + c11 - c10 - c01).norm() > tol)
      return false;
    for (const auto k : on_face)
      {
        const double s = unit[k][fr.a0], t = unit[k][fr.a1];
        if ((c00 + s * (c10 - c00) + t * (c01 - c00) - f.points[k]).norm() >
            tol)
          return false;
      }
    return true;
  }

  SlaveFacePlane::SlaveFacePlane(const ShapeEvaluator            &ev_,
                                 const FE_Q<3>                   &fe,
                                 const MasterFace                &slave,
                                 const std::vector<unsigned int> &on_face,
                                 const bool                       affine_)
    : ev(ev_)
    , points(slave.points)
    , frame(slave.face_no)
    , origin(slave.center)
    , affine(affine_)
  {
    {
      Tensor<2, 3> jac;
      evaluate_geometry(
        ev, points, origin, frame.unit(0.5, 0.5), xc, jac, phis);
      Tensor<1, 3> nref;
      nref[frame.d] = (frame.v == 0 ? -1. : 1.);
      n0            = transpose(invert(jac)) * nref;
      n0 /= n0.norm();
      for (unsigned int i = 0; i < 3; ++i)
        t1[i] = jac[i][frame.a0];
      t1 -= (t1 * n0) * n0;
      t1 /= t1.norm();
      t2 = cross_product_3d(n0, t1);
    }
    // for a parallelogram face the map is affine: (s, t) = G^-1 (p - p00)
    if (affine)
      {
        Point<3> c00, c10, c01;
        face_corners(fe, slave, on_face, frame, c00, c10, c01, nullptr);
        s1  = c10 - c00;
        s2  = c01 - c00;
        p00 = to_plane(c00 - origin);
        q1  = {{s1 * t1, s1 * t2}};
        q2  = {{s2 * t1, s2 * t2}};
      }
  }

  std::vector<Point2>
  SlaveFacePlane::outline(const ShapeEvaluator        &face_ev,
                          const std::vector<Point<3>> &X,
                          const unsigned int           face_no,
                          const unsigned int           n_sub) const
  {
    const FaceFrame     fr(face_no);
    std::vector<Point2> poly;
    const double corners[5][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}};
    for (unsigned int e = 0; e < 4; ++e)
      for (unsigned int k = 0; k < n_sub; ++k)
        {
          const double s =
            corners[e][0] + (corners[e + 1][0] - corners[e][0]) * k / n_sub;
          const double t =
            corners[e][1] + (corners[e + 1][1] - corners[e][1]) * k / n_sub;
          Tensor<1, 3> x;
          Tensor<2, 3> jac;
          evaluate_geometry(face_ev, X, origin, fr.unit(s, t), x, jac, phis);
          poly.push_back(to_plane(x));
        }
    if (signed_area(poly) < 0)
      std::reverse(poly.begin(), poly.end());
    return poly;
  }

  bool
  SlaveFacePlane::aligned(const Tensor<1, 3> &e1,
                          const Tensor<1, 3> &e2,
                          const double (&ginv)[2][2]) const
  {
    double j[2][2];
    for (unsigned int b = 0; b < 2; ++b)
      {
        const Tensor<1, 3> &sb = (b == 0 ? s1 : s2);
        j[0][b] = ginv[0][0] * (e1 * sb) + ginv[0][1] * (e2 * sb);
        j[1][b] = ginv[1][0] * (e1 * sb) + ginv[1][1] * (e2 * sb);
      }
    const double diag = std::abs(j[0][0]) + std::abs(j[1][1]);
    const double off  = std::abs(j[0][1]) + std::abs(j[1][0]);
    return off <= 1e-10 * diag || diag <= 1e-10 * off;
  }

  Point2
  SlaveFacePlane::to_reference(const Point2 &p) const
  {
    Point2 st = {{0.5, 0.5}};
    if (affine)
      {
        const double det = q1[0] * q2[1] - q1[1] * q2[0];
        const double r0 = p[0] - p00[0], r1 = p[1] - p00[1];
        st[0] = (q2[1] * r0 - q2[0] * r1) / det;
        st[1] = (-q1[1] * r0 + q1[0] * r1) / det;
        for (auto &c : st)
          c = std::min(1., std::max(0., c));
        return st;
      }
    for (unsigned int it = 0; it < 50; ++it)
      {
        Tensor<1, 3> x;
        Tensor<2, 3> jac;
        evaluate_geometry(
          ev, points, origin, frame.unit(st[0], st[1]), x, jac, phis);
        const Point2 q  = to_plane(x);
        const double r0 = p[0] - q[0], r1 = p[1] - q[1];
        double       J[2][2];
        for (unsigned int i = 0; i < 2; ++i)
          {
            const Tensor<1, 3> &t = (i == 0 ? t1 : t2);
            J[i][0]               = 0;
            J[i][1]               = 0;
            for (unsigned int c = 0; c < 3; ++c)
              {
                J[i][0] += t[c] * jac[c][frame.a0];
                J[i][1] += t[c] * jac[c][frame.a1];
              }
          }
        const double det = J[0][0] * J[1][1] - J[0][1] * J[1][0];
        const double ds  = (J[1][1] * r0 - J[0][1] * r1) / det;
        const double dt  = (-J[1][0] * r0 + J[0][0] * r1) / det;
        st[0] += ds;
        st[1] += dt;
        if (std::abs(ds) + std::abs(dt) < 1e-14)
          break;
      }
    // points on the slave outline: round-off must not leave the face
    for (auto &c : st)
      c = std::min(1., std::max(0., c));
    return st;
  }

  AffineFaceMap
  make_affine_face_map(const unsigned int               mi,
                       const FE_Q<3>                   &fm,
                       const MasterFace                &mf,
                       const std::vector<unsigned int> &mfn,
                       const Point<3>                  &origin,
                       Tensor<1, 3>                    &nm)
  {
    AffineFaceMap md{
      mi, is_affine_face(fm, mf, mfn), {}, {}, {}, {{0, 0}, {0, 0}}};
    if (md.affine)
      {
        const FaceFrame mframe(mf.face_no);
        Point<3>        cell_center;
        for (const auto &x : mf.points)
          cell_center += x / static_cast<double>(mf.points.size());
        Point<3> c00, c10, c01;
        face_corners(fm, mf, mfn, mframe, c00, c10, c01, nullptr);
        md.c00 = c00 - origin;
        md.e1  = c10 - origin;
        md.e2  = c01 - origin;
        md.e1 -= md.c00;
        md.e2 -= md.c00;
        nm = cross_product_3d(md.e1, md.e2);
        nm /= nm.norm();
        if (nm * (Point<3>(origin + md.c00) - cell_center) < 0)
          nm = -nm;
        const double g11 = md.e1 * md.e1, g12 = md.e1 * md.e2,
                     g22 = md.e2 * md.e2;
        const double det = g11 * g22 - g12 * g12;
        md.ginv[0][0]    = g22 / det;
        md.ginv[0][1]    = -g12 / det;
        md.ginv[1][0]    = -g12 / det;
        md.ginv[1][1]    = g11 / det;
      }
    return md;
  }

  void
  overlap_rule(const std::vector<Point2>          &ref,
               const unsigned int                  pmax,
               const bool                          exact,
               const bool                          aligned,
               std::vector<std::array<double, 3>> &rule)
  {
    rule.clear();
    double smin = 1, smax = 0, tmin = 1, tmax = 0;
    for (const auto &p : ref)
      {
        smin = std::min(smin, p[0]);
        smax = std::max(smax, p[0]);
        tmin = std::min(tmin, p[1]);
        tmax = std::max(tmax, p[1]);
      }
    const double box_area = (smax - smin) * (tmax - tmin);
    if (aligned && std::abs(signed_area(ref) - box_area) <= 1e-12 * box_area)
      {
        // the overlap is a rectangle in both faces' reference coordinates
        // (structured meshes of a flat interface): the integrands are
        // tensor polynomials of degree 2 max(p) in each direction, which
        // max(p) + 1 Gauss points per direction integrate exactly
        const QGauss<1> g(pmax + 1);
        for (unsigned int i = 0; i < g.size(); ++i)
          for (unsigned int j = 0; j < g.size(); ++j)
            rule.push_back({{smin + (smax - smin) * g.point(i)[0],
                             tmin + (tmax - tmin) * g.point(j)[0],
                             g.weight(i) * g.weight(j) * box_area}});
        return;
      }
    Point2 centroid = {{0, 0}};
    for (const auto &p : ref)
      {
        centroid[0] += p[0] / ref.size();
        centroid[1] += p[1] / ref.size();
      }
    // degree 4 max(p) + 1: the mass matrix of the face, and with it the
    // dual basis, is integrated exactly, so it does not depend on how the
    // overlaps are cut into triangles (results keep the symmetry of the
    // scene); non-affine faces get two more points
    const QGauss<1> g(2 * pmax + (exact ? 1 : 3));
    // a fan from the centroid (a fan from a vertex breaks down on the
    // degenerate vertices clipping leaves: measured)
    for (unsigned int e = 0; e < ref.size(); ++e)
      {
        const Point2 &A = centroid, &B = ref[e], &C = ref[(e + 1) % ref.size()];
        const double  det =
          (B[0] - A[0]) * (C[1] - A[1]) - (B[1] - A[1]) * (C[0] - A[0]);
        // signed: the fan of a polygon that is not star-shaped about
        // its centroid still integrates exactly (folds cancel)
        if (det == 0)
          continue;
        for (unsigned int i = 0; i < g.size(); ++i)
          for (unsigned int j = 0; j < g.size(); ++j)
            {
              // collapsed (Duffy) rule on the triangle A, B, C
              const double u = g.point(i)[0], v = g.point(j)[0];
              rule.push_back({{A[0] + u * (B[0] - A[0]) + u * v * (C[0] - B[0]),
                               A[1] + u * (B[1] - A[1]) + u * v * (C[1] - B[1]),
                               g.weight(i) * g.weight(j) * u * det}});
            }
      }
  }
} // namespace meshtie
