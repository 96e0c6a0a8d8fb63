#include <deal.II/base/array_view.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/lac/full_matrix.h>

#include <meshtie/ties/mortar.h>

#include <array>
#include <limits>
#include <cmath>

namespace meshtie
{
  namespace
  {
    using Point2 = std::array<double, 2>;

    /** Free reference directions of face @p f and the fixed one. */
    struct FaceFrame
    {
      unsigned int a0, a1, d;
      double       v;
      explicit FaceFrame(const unsigned int f)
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
      /** |dx/ds x dx/dt|: the surface element of the face, from the cell Jacobian. */
      double
      area_element(const Tensor<2, 3> &jac) const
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
      unit(const double s, const double t) const
      {
        Point<3> xi;
        xi[a0] = s;
        xi[a1] = t;
        xi[d]  = v;
        return xi;
      }
    };

    /**
     * Position (relative to @p origin) and Jacobian of a cell's isoparametric
     * geometry; the shape function values are left in @p phi.
     */
    void
    evaluate(const ShapeEvaluator &       ev,
             const std::vector<Point<3>> &X,
             const Point<3> &             origin,
             const Point<3> &             xi,
             Tensor<1, 3> &               x,
             Tensor<2, 3> &               jac,
             std::vector<double> &        phi_values)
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

    /** Sutherland-Hodgman: @p subject clipped by the convex, counter-clockwise @p clip. */
    std::vector<Point2>
    clip_polygon(const std::vector<Point2> &subject, const std::vector<Point2> &clip)
    {
      std::vector<Point2> out = subject;
      for (unsigned int e = 0; e < clip.size() && !out.empty(); ++e)
        {
          const Point2 a = clip[e], b = clip[(e + 1) % clip.size()];
          auto side = [&](const Point2 &p) {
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
                  out.push_back({{p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])}});
                }
            }
        }
      return out;
    }

    /**
     * Whether face @p f of a cell is a parallelogram, its support points where
     * the affine map of its corners puts them (to 1e-10 of its diameter).
     */
    bool
    is_affine(const FE_Q<3> &fe, const MasterFace &f, const std::vector<unsigned int> &on_face)
    {
      const FaceFrame fr(f.face_no);
      const auto &    unit = fe.get_unit_support_points();
      Point<3>        c00, c10, c01, c11;
      for (const auto k : on_face)
          {
            const double s = unit[k][fr.a0], t = unit[k][fr.a1];
            if (s == 0 && t == 0)
              c00 = f.points[k];
            else if (s == 1 && t == 0)
              c10 = f.points[k];
            else if (s == 0 && t == 1)
              c01 = f.points[k];
            else if (s == 1 && t == 1)
              c11 = f.points[k];
          }
      const double tol = 1e-10 * f.diameter;
      if ((c00 + c11 - c10 - c01).norm() > tol)
        return false;
      for (const auto k : on_face)
        {
          const double s = unit[k][fr.a0], t = unit[k][fr.a1];
          if ((c00 + s * (c10 - c00) + t * (c01 - c00) - f.points[k]).norm() > tol)
            return false;
        }
      return true;
    }
  } // namespace

  MortarIntegrator::MortarIntegrator(const MasterSurface &                surface_,
                                     const bool                           rigid_correction_,
                                     const unsigned int                   edge_subdivisions_,
                                     const bool                           element_based_,
                                     const double                         cos_angle_,
                                     const std::function<double(double)> &max_distance_)
    : surface(surface_)
    , rigid_correction(rigid_correction_)
    , edge_subdivisions(edge_subdivisions_)
    , element_based(element_based_)
    , cos_angle(cos_angle_)
    , max_distance(max_distance_)
  {}

  const FE_Q<3> &
  MortarIntegrator::fe(const unsigned int degree) const
  {
    auto &f = fe_cache[degree];
    if (!f)
      f = std::make_unique<FE_Q<3>>(QGaussLobatto<1>(degree + 1));
    return *f;
  }

  const std::vector<unsigned int> &
  MortarIntegrator::face_nodes(const unsigned int degree, const unsigned int face_no) const
  {
    auto &n = nodes_cache[{degree, face_no}];
    if (n.empty())
      {
        const FE_Q<3> &q = fe(degree);
        for (unsigned int k = 0; k < q.n_dofs_per_cell(); ++k)
          if (q.has_support_on_face(k, face_no))
            n.push_back(k);
      }
    return n;
  }

  MortarFaceResult
  MortarIntegrator::integrate(const MasterFace &                             slave,
                              const std::vector<unsigned int> &              candidates,
                              const std::vector<bool> &                      tied,
                              std::map<types::global_dof_index, MortarRow> & rows) const
  {
    MortarFaceResult               result;
    const FE_Q<3> &                fs = fe(slave.degree);
    const unsigned int             ns = fs.n_dofs_per_cell();
    const std::vector<unsigned int> &fn = face_nodes(slave.degree, slave.face_no);
    const unsigned int             nf = fn.size();
    const FaceFrame                sframe(slave.face_no);
    const Point<3>                 origin = slave.center;
    const bool            slave_affine = is_affine(fs, slave, fn);
    const ShapeEvaluator &es           = surface.evaluator(slave.degree);
    std::vector<double>   phis;

    // the plane tangent to the slave face at its centre
    Tensor<1, 3> xc, t1, t2, n0;
    {
      Tensor<2, 3> jac;
      evaluate(es, slave.points, origin, sframe.unit(0.5, 0.5), xc, jac, phis);
      Tensor<1, 3> nref;
      nref[sframe.d] = (sframe.v == 0 ? -1. : 1.);
      n0 = transpose(invert(jac)) * nref;
      n0 /= n0.norm();
      for (unsigned int i = 0; i < 3; ++i)
        t1[i] = jac[i][sframe.a0];
      t1 -= (t1 * n0) * n0;
      t1 /= t1.norm();
      t2 = cross_product_3d(n0, t1);
    }
    auto to_plane = [&](const Tensor<1, 3> &x) -> Point2 {
      return {{(x - xc) * t1, (x - xc) * t2}};
    };

    // outline of a face in plane coordinates, counter-clockwise
    auto outline = [&](const ShapeEvaluator &ev,
                       const std::vector<Point<3>> &X,
                       const unsigned int           face_no,
                       const unsigned int           n_sub) {
      const FaceFrame     fr(face_no);
      std::vector<Point2> poly;
      const double        corners[5][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0, 0}};
      for (unsigned int e = 0; e < 4; ++e)
        for (unsigned int k = 0; k < n_sub; ++k)
          {
            const double s = corners[e][0] + (corners[e + 1][0] - corners[e][0]) * k / n_sub;
            const double t = corners[e][1] + (corners[e + 1][1] - corners[e][1]) * k / n_sub;
            Tensor<1, 3> x;
            Tensor<2, 3> jac;
            evaluate(ev, X, origin, fr.unit(s, t), x, jac, phis);
            poly.push_back(to_plane(x));
          }
      if (signed_area(poly) < 0)
        std::reverse(poly.begin(), poly.end());
      return poly;
    };
    const std::vector<Point2> slave_poly = outline(es, slave.points, slave.face_no, 1);
    const double              slave_plane_area = signed_area(slave_poly);

    // slave reference coordinates (s, t) of a point of the plane (Newton)
    // for a parallelogram face the map is affine: (s, t) = G^-1 (p - p00)
    Point2 p00 = {{0, 0}}, q1 = {{0, 0}}, q2 = {{0, 0}};
    Tensor<1, 3> s1, s2; // the slave face's corner edges, when it is a parallelogram
    if (slave_affine)
      {
        const auto &unit = fs.get_unit_support_points();
        Point<3>    c00, c10, c01;
        for (const auto k : fn)
          {
            const double s = unit[k][sframe.a0], t = unit[k][sframe.a1];
            if (s == 0 && t == 0)
              c00 = slave.points[k];
            else if (s == 1 && t == 0)
              c10 = slave.points[k];
            else if (s == 0 && t == 1)
              c01 = slave.points[k];
          }
        s1  = c10 - c00;
        s2  = c01 - c00;
        p00 = to_plane(c00 - origin);
        q1  = {{s1 * t1, s1 * t2}};
        q2  = {{s2 * t1, s2 * t2}};
      }
    // whether the reference directions of an affine master face (corner
    // edges e1, e2, inverse metric ginv) follow those of the affine slave face:
    // each master coordinate depends on one slave coordinate only
    auto aligned = [&](const Tensor<1, 3> &e1, const Tensor<1, 3> &e2, const double (&ginv)[2][2]) {
      double j[2][2];
      for (unsigned int b = 0; b < 2; ++b)
        {
          const Tensor<1, 3> &sb = (b == 0 ? s1 : s2);
          j[0][b]                = ginv[0][0] * (e1 * sb) + ginv[0][1] * (e2 * sb);
          j[1][b]                = ginv[1][0] * (e1 * sb) + ginv[1][1] * (e2 * sb);
        }
      const double diag = std::abs(j[0][0]) + std::abs(j[1][1]);
      const double off  = std::abs(j[0][1]) + std::abs(j[1][0]);
      return off <= 1e-10 * diag || diag <= 1e-10 * off;
    };
    auto to_reference = [&](const Point2 &p) -> Point2 {
      Point2 st = {{0.5, 0.5}};
      if (slave_affine)
        {
          const double det = q1[0] * q2[1] - q1[1] * q2[0];
          const double r0 = p[0] - p00[0], r1 = p[1] - p00[1];
          st[0]           = (q2[1] * r0 - q2[0] * r1) / det;
          st[1]           = (-q1[1] * r0 + q1[0] * r1) / det;
          for (auto &c : st)
            c = std::min(1., std::max(0., c));
          return st;
        }
      for (unsigned int it = 0; it < 50; ++it)
        {
          Tensor<1, 3> x;
          Tensor<2, 3> jac;
          evaluate(es, slave.points, origin, sframe.unit(st[0], st[1]), x, jac, phis);
          const Point2 q = to_plane(x);
          const double r0 = p[0] - q[0], r1 = p[1] - q[1];
          double       J[2][2];
          for (unsigned int i = 0; i < 2; ++i)
            {
              const Tensor<1, 3> &t = (i == 0 ? t1 : t2);
              J[i][0]               = 0;
              J[i][1]               = 0;
              for (unsigned int c = 0; c < 3; ++c)
                {
                  J[i][0] += t[c] * jac[c][sframe.a0];
                  J[i][1] += t[c] * jac[c][sframe.a1];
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
    };

    // quadrature points of all overlap segments
    struct QP
    {
      double              w;
      std::vector<double> phi; // slave face shape functions
      unsigned int        master;
      std::vector<double> values; // master cell shape functions at x_p
      Tensor<1, 3>        offset; // x_s - x_p
    };
    // the points of all segments, in storage reused from face to face (the
    // vectors inside keep their memory)
    thread_local std::vector<QP> pool;
    unsigned int                 n_points  = 0;
    auto                         new_point = [&]() -> QP & {
      if (n_points == pool.size())
        pool.emplace_back();
      return pool[n_points++];
    };
    // the candidate master faces that face the slave face, with the affine
    // map of those that are parallelograms: x_p = c00 + s e1 + t e2, no Newton
    struct MasterData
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
        sm                    = ginv[0][0] * b1 + ginv[0][1] * b2;
        tm                    = ginv[1][0] * b1 + ginv[1][1] * b2;
        return d - sm * e1 - tm * e2;
      }
    };
    std::vector<MasterData> masters;
    for (const unsigned int mi : candidates)
      {
        const MasterFace &mf = surface.faces[mi];
        const FE_Q<3> &   fm = fe(mf.degree);
        const std::vector<unsigned int> &mfn = face_nodes(mf.degree, mf.face_no);
        MasterData md{mi, is_affine(fm, mf, mfn), {}, {}, {}, {{0, 0}, {0, 0}}};
        const FaceFrame mframe(mf.face_no);
        Tensor<1, 3>    nm;
        if (md.affine)
          {
            const auto &unit = fm.get_unit_support_points();
            Point<3>    cell_center;
            for (const auto &x : mf.points)
              cell_center += x / static_cast<double>(mf.points.size());
            for (const auto k : mfn)
              {
                const double s = unit[k][mframe.a0], t = unit[k][mframe.a1];
                if (s == 0 && t == 0)
                  md.c00 = mf.points[k] - origin;
                else if (s == 1 && t == 0)
                  md.e1 = mf.points[k] - origin;
                else if (s == 0 && t == 1)
                  md.e2 = mf.points[k] - origin;
              }
            md.e1 -= md.c00;
            md.e2 -= md.c00;
            nm = cross_product_3d(md.e1, md.e2);
            nm /= nm.norm();
            if (nm * (Point<3>(origin + md.c00) - cell_center) < 0)
              nm = -nm;
            const double g11 = md.e1 * md.e1, g12 = md.e1 * md.e2, g22 = md.e2 * md.e2;
            const double det = g11 * g22 - g12 * g12;
            md.ginv[0][0]    = g22 / det;
            md.ginv[0][1]    = -g12 / det;
            md.ginv[1][0]    = -g12 / det;
            md.ginv[1][1]    = g11 / det;
          }
        // facing each other?
        Tensor<1, 3> normal = nm;
        if (!md.affine)
          // (the centre may project outside the master face: the Newton
          // iteration then stops at the face's edge, where the normal is
          // still the face's)
          normal = surface.project(mf, Point<3>(origin + xc), 0.5).normal;
        if (normal * n0 <= -cos_angle)
          masters.push_back(md);
      }
    for (const auto &md : (element_based ? std::vector<MasterData>() : masters))
      {
        const unsigned int mi            = md.mi;
        const MasterFace & mf            = surface.faces[mi];
        const bool         master_affine = md.affine;
        const FaceFrame    mframe(mf.face_no);
        // faces that are parallelograms map straight edges to straight
        // edges and polynomials to polynomials: one piece per edge and a
        // Gauss rule of 2 max(p) + 1 points integrate exactly. Otherwise the master
        // edges are curves in the slave's reference coordinates: subdivide
        // them and raise the rule (the error falls like n^-4, measured).
        const bool         exact = slave_affine && master_affine;
        const unsigned int n_sub =
          edge_subdivisions > 0 ? edge_subdivisions : (exact ? 1 : 16);
        const std::vector<Point2> master_poly = outline(surface.evaluator(mf.degree), mf.points, mf.face_no, n_sub);
        const std::vector<Point2> overlap     = clip_polygon(master_poly, slave_poly);
        if (overlap.size() < 3 || signed_area(overlap) < 1e-12 * slave_plane_area)
          continue;
        std::vector<Point2> ref;
        for (const auto &p : overlap)
          ref.push_back(to_reference(p));
        // (the map from the plane to (s, t) may reverse the orientation)
        if (signed_area(ref) < 0)
          std::reverse(ref.begin(), ref.end());
        if (!(signed_area(ref) > 1e-12))
          continue;
        // the segment's quadrature in the slave's reference coordinates
        // (s, t, weight of the reference measure)
        thread_local std::vector<std::array<double, 3>> rule;
        rule.clear();
        const unsigned int pmax = std::max(slave.degree, mf.degree);
        double smin = 1, smax = 0, tmin = 1, tmax = 0;
        for (const auto &p : ref)
          {
            smin = std::min(smin, p[0]);
            smax = std::max(smax, p[0]);
            tmin = std::min(tmin, p[1]);
            tmax = std::max(tmax, p[1]);
          }
        const double box_area = (smax - smin) * (tmax - tmin);
        if (exact && aligned(md.e1, md.e2, md.ginv) &&
            std::abs(signed_area(ref) - box_area) <= 1e-12 * box_area)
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
          }
        else
          {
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
        const unsigned int segment_start = n_points;
        Point<3>           start;
        bool               have_start = false;
        bool               ok         = true;
        double             area       = 0;
        for (const auto &q : rule)
          {
            const Point<3> xi = sframe.unit(q[0], q[1]);
            Tensor<1, 3>   x;
            Tensor<2, 3>   jac;
            evaluate(es, slave.points, origin, xi, x, jac, phis);
            QP &qp = new_point();
            qp.w   = q[2] * sframe.area_element(jac);
            qp.phi.resize(nf);
            for (unsigned int k = 0; k < nf; ++k)
              qp.phi[k] = phis[fn[k]];
            const Point<3> xs = origin + x;
            qp.master         = mi;
            if (master_affine)
              {
                double sm, tm;
                qp.offset = md.locate(x, sm, tm);
                surface.evaluator(mf.degree).evaluate(mframe.unit(sm, tm), qp.values);
              }
            else
              {
                const Projection proj =
                  surface.project(mf, xs, 0.5, have_start ? &start : nullptr);
                // the next point is close by: start from this one
                start      = proj.unit;
                have_start = proj.converged;
                if (!proj.converged)
                  {
                    ok = false;
                    break;
                  }
                qp.values = proj.values;
                qp.offset = xs - proj.point;
              }
            if (qp.offset.norm() > max_distance(mf.diameter))
              {
                ok = false;
                break;
              }
            area += qp.w;
          }
        if (!ok)
          {
            n_points = segment_start;
            ++result.dropped_segments;
            continue;
          }
        result.covered_area[mf.body] += area;
        result.exact = result.exact && exact;
      }
    if (element_based)
      {
        // element-based integration (the cheap variant): a Gauss rule on the
        // whole slave face, every point projected onto the facing candidate
        // that contains its projection; no clipping, so the master's kinks
        // inside the slave face are not resolved (the patch test is not exact)
        const QGauss<1> g(2 * slave.degree + 2);
        std::map<unsigned int, double> area_of;
        for (unsigned int i = 0; i < g.size(); ++i)
          for (unsigned int j = 0; j < g.size(); ++j)
            {
              const Point<3> xi = sframe.unit(g.point(i)[0], g.point(j)[0]);
              Tensor<1, 3>   x;
              Tensor<2, 3>   jac;
              evaluate(es, slave.points, origin, xi, x, jac, phis);
              const Point<3> xs   = origin + x;
              double         best = std::numeric_limits<double>::max();
              QP *           qp   = nullptr;
              for (const auto &md : masters)
                {
                  const MasterFace &mf = surface.faces[md.mi];
                  std::vector<double> values;
                  Tensor<1, 3>        offset;
                  if (md.affine)
                    {
                      double       sm, tm;
                      const double eps = 1e-12;
                      offset           = md.locate(x, sm, tm);
                      if (sm < -eps || sm > 1 + eps || tm < -eps || tm > 1 + eps)
                        continue;
                      surface.evaluator(mf.degree)
                        .evaluate(FaceFrame(mf.face_no).unit(sm, tm), values);
                    }
                  else
                    {
                      const Projection proj = surface.project(mf, xs, 1e-12);
                      if (!proj.converged || !proj.inside)
                        continue;
                      values = proj.values;
                      offset = xs - proj.point;
                    }
                  const double dist = offset.norm();
                  const double tol  = 1e-12 * mf.diameter;
                  // a closer face wins; of equally close ones (a point over a
                  // master edge) the first in mesh order
                  if (dist > max_distance(mf.diameter) ||
                      !(dist < best - tol || (dist <= best + tol && qp != nullptr && md.mi < qp->master)))
                    continue;
                  best = dist;
                  if (qp == nullptr)
                    qp = &new_point();
                  qp->w      = g.weight(i) * g.weight(j) * sframe.area_element(jac);
                  qp->master = md.mi;
                  qp->values = values;
                  qp->offset = offset;
                  qp->phi.resize(nf);
                  for (unsigned int k = 0; k < nf; ++k)
                    qp->phi[k] = phis[fn[k]];
                }
              if (qp != nullptr)
                area_of[surface.faces[qp->master].body] += qp->w;
            }
        for (const auto &a : area_of)
          result.covered_area[a.first] += a.second;
      }
    if (n_points == 0)
      return result;
    const ArrayView<const QP> points(pool.data(), n_points);

    // full-face integrals of the face shape functions (Gauss, exact for flat
    // faces); only for faces that overlap a master face
    std::vector<double> d_full(nf, 0.);
    {
      const QGauss<1> g(slave.degree + 2);
      for (unsigned int i = 0; i < g.size(); ++i)
        for (unsigned int j = 0; j < g.size(); ++j)
          {
            const Point<3> xi = sframe.unit(g.point(i)[0], g.point(j)[0]);
            Tensor<1, 3>   x;
            Tensor<2, 3>   jac;
            evaluate(es, slave.points, origin, xi, x, jac, phis);
            const double w = g.weight(i) * g.weight(j) * sframe.area_element(jac);
            result.face_area += w;
            for (unsigned int k = 0; k < nf; ++k)
              d_full[k] += w * phis[fn[k]];
          }
    }


    // mass matrix of the face shape functions over the covered part
    FullMatrix<double> mc(nf, nf);
    for (const auto &qp : points)
      for (unsigned int k = 0; k < nf; ++k)
        {
          const double a = qp.w * qp.phi[k];
          for (unsigned int l = 0; l < nf; ++l)
            mc(k, l) += a * qp.phi[l];
        }
    std::vector<double> dc(nf, 0.);
    for (unsigned int k = 0; k < nf; ++k)
      for (unsigned int l = 0; l < nf; ++l)
        dc[k] += mc(l, k);

    // one dual basis per set of tied nodes (the components usually share it)
    std::vector<bool> done(3, false);
    for (unsigned int c0 = 0; c0 < 3; ++c0)
      {
        if (done[c0])
          continue;
        std::vector<unsigned int> comps;
        for (unsigned int c = c0; c < 3; ++c)
          {
            bool same = true;
            for (unsigned int j = 0; j < nf; ++j)
              same = same && tied[c * nf + j] == tied[c0 * nf + j];
            if (same)
              {
                comps.push_back(c);
                done[c] = true;
              }
          }
        std::vector<unsigned int> act, rem;
        for (unsigned int j = 0; j < nf; ++j)
          (tied[c0 * nf + j] ? act : rem).push_back(j);
        if (act.empty())
          continue;
        const unsigned int na = act.size();
        // untied shape functions are given to the tied ones: phi_l + gamma_l sum_b phi_b
        double sum_full = 0;
        for (const auto l : act)
          sum_full += d_full[l];
        std::vector<double> gamma(na);
        for (unsigned int l = 0; l < na; ++l)
          gamma[l] = rem.empty() ? 0. : d_full[act[l]] / sum_full;
        FullMatrix<double> n_mat(na, na);
        for (unsigned int l = 0; l < na; ++l)
          for (unsigned int k = 0; k < na; ++k)
            {
              double v = mc(act[l], act[k]);
              for (const auto b : rem)
                v += gamma[l] * mc(b, act[k]);
              n_mat(l, k) = v;
            }
        // a = D N^-1; a nearly singular N (a sliver of coverage) leaves the
        // face out for these DoFs (each face's equation is consistent on its own)
        FullMatrix<double> n_inv(na, na);
        n_inv.invert(n_mat);
        const double rcond = 1. / (n_mat.l1_norm() * n_inv.l1_norm());
        if (!(rcond > 1e-12))
          {
            ++result.singular;
            continue;
          }
        FullMatrix<double> a(na, na);
        for (unsigned int i = 0; i < na; ++i)
          for (unsigned int l = 0; l < na; ++l)
            a(i, l) = dc[act[i]] * n_inv(i, l);

        // dense sums per master face, put into the rows once per face
        const unsigned int nc = comps.size();
        std::map<unsigned int, std::vector<double>> master_sums;
        std::vector<double> removed_sums(na * nc * rem.size(), 0.);
        std::vector<Tensor<1, 3>> moments(na * nc);
        std::vector<double> psi(na);
        for (const auto &qp : points)
          {
            double removed = 0;
            for (const auto b : rem)
              removed += qp.phi[b];
            for (unsigned int i = 0; i < na; ++i)
              {
                psi[i] = 0;
                for (unsigned int l = 0; l < na; ++l)
                  psi[i] += a(i, l) * (qp.phi[act[l]] + gamma[l] * removed);
              }
            const unsigned int  nsm = qp.values.size();
            const Tensor<1, 3> & r    = qp.offset;
            std::vector<double> &sums = master_sums[qp.master];
            sums.resize(na * nc * 3 * nsm, 0.);
            // u_s,c = u_m,c(x_p): only the master's face shape functions are
            // non-zero there; the rotation term W_m (x_s - x_p) goes in as the
            // moment R_i = int psi_i (x_s - x_p), times W_m at the node's own
            // projection (W_m is constant for the rigid and linear fields it
            // must reproduce), added when the rows are complete
            for (unsigned int ci = 0; ci < nc; ++ci)
              {
                const unsigned int c = comps[ci];
                for (unsigned int k = 0; k < nsm; ++k)
                  {
                    const double v = qp.values[k];
                    if (v == 0)
                      continue;
                    for (unsigned int i = 0; i < na; ++i)
                      sums[((i * nc + ci) * 3 + c) * nsm + k] += psi[i] * qp.w * v;
                  }
                if (rigid_correction)
                  for (unsigned int i = 0; i < na; ++i)
                    moments[i * nc + ci] += psi[i] * qp.w * r;
                for (unsigned int i = 0; i < na; ++i)
                  for (unsigned int bi = 0; bi < rem.size(); ++bi)
                    removed_sums[(i * nc + ci) * rem.size() + bi] +=
                      psi[i] * qp.w * qp.phi[rem[bi]];
              }
          }
        // the rows of this face's tied DoFs, looked up once
        std::vector<MortarRow *> row_of(na * nc);
        for (unsigned int i = 0; i < na; ++i)
          for (unsigned int ci = 0; ci < nc; ++ci)
            row_of[i * nc + ci] = &rows[slave.dofs[comps[ci] * ns + fn[act[i]]]];
        for (const auto &ms : master_sums)
          {
            const MasterFace & mf  = surface.faces[ms.first];
            const unsigned int nsm = mf.dofs.size() / 3;
            for (unsigned int i = 0; i < na * nc; ++i)
              {
                MortarRow &   row = *row_of[i];
                const double *src = &ms.second[i * 3 * nsm];
                for (unsigned int q = 0; q < 3 * nsm; ++q)
                  if (src[q] != 0)
                    row.entries.emplace_back(mf.dofs[q], src[q]);
              }
          }
        for (unsigned int i = 0; i < na; ++i)
          for (unsigned int ci = 0; ci < nc; ++ci)
            {
              MortarRow &row = *row_of[i * nc + ci];
              row.moment += moments[i * nc + ci];
              for (unsigned int bi = 0; bi < rem.size(); ++bi)
                row.entries.emplace_back(slave.dofs[comps[ci] * ns + fn[rem[bi]]],
                                         -removed_sums[(i * nc + ci) * rem.size() + bi]);
              row.d += dc[act[i]];
              row.d_full += d_full[act[i]];
            }
      }
    return result;
  }
} // namespace meshtie
