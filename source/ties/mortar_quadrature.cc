#include <deal.II/base/array_view.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/lac/full_matrix.h>

#include <meshtie/ties/mortar.h>
#include <meshtie/ties/mortar_geometry.h>

#include <array>
#include <cmath>
#include <limits>

// The quadrature points of a slave face's mortar integrals: the master faces
// it faces, and on the covered part of the face either the segments of the
// clipped overlap polygons (flat faces) or the slave element's own points
// projected on the masters (curved or distorted faces).
namespace meshtie
{
  std::vector<AffineFaceMap>
  MortarIntegrator::facing_masters(
    const SlaveFacePlane            &plane,
    const std::vector<unsigned int> &candidates) const
  {
    std::vector<AffineFaceMap> masters;
    for (const unsigned int mi : candidates)
      {
        const MasterFace   &mf = surface.faces[mi];
        Tensor<1, 3>        nm;
        const AffineFaceMap md =
          make_affine_face_map(mi,
                               fe(mf.degree),
                               mf,
                               face_nodes(mf.degree, mf.face_no),
                               plane.origin,
                               nm);
        // facing each other?
        Tensor<1, 3> normal = nm;
        if (!md.affine)
          // (the centre may project outside the master face: the Newton
          // iteration then stops at the face's edge, where the normal is
          // still the face's)
          normal =
            surface.project(mf, Point<3>(plane.origin + plane.xc), 0.5).normal;
        if (normal * plane.n0 <= -cos_angle)
          masters.push_back(md);
      }
    return masters;
  }

  void
  MortarIntegrator::segment_points(const MasterFace          &slave,
                                   const SlaveFacePlane      &plane,
                                   const std::vector<Point2> &slave_poly,
                                   const AffineFaceMap       &md,
                                   MortarFaceResult          &result,
                                   PointPool                 &pool) const
  {
    const std::vector<unsigned int> &fn =
      face_nodes(slave.degree, slave.face_no);
    const unsigned int               nf            = fn.size();
    const unsigned int               mi            = md.mi;
    const MasterFace                &mf            = surface.faces[mi];
    const bool                       master_affine = md.affine;
    const FaceFrame                  mframe(mf.face_no);
    thread_local std::vector<double> phis;
    const double                     slave_plane_area = signed_area(slave_poly);
    // faces that are parallelograms map straight edges to straight
    // edges and polynomials to polynomials: one piece per edge and a
    // Gauss rule of 2 max(p) + 1 points integrate exactly. Otherwise the master
    // edges are curves in the slave's reference coordinates: subdivide
    // them and raise the rule (the error falls like n^-4, measured).
    const bool         exact = plane.affine && master_affine;
    const unsigned int n_sub =
      edge_subdivisions > 0 ? edge_subdivisions : (exact ? 1 : 16);
    const std::vector<Point2> master_poly =
      plane.outline(surface.evaluator(mf.degree), mf.points, mf.face_no, n_sub);
    const std::vector<Point2> overlap = clip_polygon(master_poly, slave_poly);
    if (overlap.size() < 3 || signed_area(overlap) < 1e-12 * slave_plane_area)
      return;
    std::vector<Point2> ref;
    for (const auto &p : overlap)
      ref.push_back(plane.to_reference(p));
    // (the map from the plane to (s, t) may reverse the orientation)
    if (signed_area(ref) < 0)
      std::reverse(ref.begin(), ref.end());
    if (!(signed_area(ref) > 1e-12))
      return;
    // the segment's quadrature in the slave's reference coordinates
    // (s, t, weight of the reference measure)
    thread_local std::vector<std::array<double, 3>> rule;
    overlap_rule(ref,
                 std::max(slave.degree, mf.degree),
                 exact,
                 exact && plane.aligned(md.e1, md.e2, md.ginv),
                 rule);
    const unsigned int segment_start = pool.size;
    Point<3>           start;
    bool               have_start = false;
    bool               ok         = true;
    double             area       = 0;
    for (const auto &q : rule)
      {
        const Point<3> xi = plane.frame.unit(q[0], q[1]);
        Tensor<1, 3>   x;
        Tensor<2, 3>   jac;
        evaluate_geometry(
          plane.ev, slave.points, plane.origin, xi, x, jac, phis);
        MortarPoint &qp = pool.add();
        qp.w            = q[2] * plane.frame.area_element(jac);
        qp.phi.resize(nf);
        for (unsigned int k = 0; k < nf; ++k)
          qp.phi[k] = phis[fn[k]];
        const Point<3> xs = plane.origin + x;
        qp.master         = mi;
        if (master_affine)
          {
            double sm, tm;
            qp.offset = md.locate(x, sm, tm);
            surface.evaluator(mf.degree).evaluate(mframe.unit(sm, tm),
                                                  qp.values);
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
        pool.size = segment_start;
        ++result.dropped_segments;
        return;
      }
    result.covered_area[mf.body] += area;
    result.exact = result.exact && exact;
  }

  void
  MortarIntegrator::element_points(const MasterFace                 &slave,
                                   const SlaveFacePlane             &plane,
                                   const std::vector<AffineFaceMap> &masters,
                                   MortarFaceResult                 &result,
                                   PointPool                        &pool) const
  {
    // element-based integration (the cheap variant): a Gauss rule on the
    // whole slave face, every point projected onto the facing candidate
    // that contains its projection; no clipping, so the master's kinks
    // inside the slave face are not resolved (the patch test is not exact)
    const std::vector<unsigned int> &fn =
      face_nodes(slave.degree, slave.face_no);
    const unsigned int               nf = fn.size();
    thread_local std::vector<double> phis;
    const QGauss<1>                  g(2 * slave.degree + 2);
    std::map<unsigned int, double>   area_of;
    for (unsigned int i = 0; i < g.size(); ++i)
      for (unsigned int j = 0; j < g.size(); ++j)
        {
          const Point<3> xi = plane.frame.unit(g.point(i)[0], g.point(j)[0]);
          Tensor<1, 3>   x;
          Tensor<2, 3>   jac;
          evaluate_geometry(
            plane.ev, slave.points, plane.origin, xi, x, jac, phis);
          const Point<3> xs   = plane.origin + x;
          double         best = std::numeric_limits<double>::max();
          MortarPoint   *qp   = nullptr;
          for (const auto &md : masters)
            {
              const MasterFace   &mf = surface.faces[md.mi];
              std::vector<double> values;
              Tensor<1, 3>        offset;
              if (md.affine)
                {
                  double       sm, tm;
                  const double eps = 1e-12;
                  offset           = md.locate(x, sm, tm);
                  if (sm < -eps || sm > 1 + eps || tm < -eps || tm > 1 + eps)
                    continue;
                  surface.evaluator(mf.degree).evaluate(
                    FaceFrame(mf.face_no).unit(sm, tm), values);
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
                  !(dist < best - tol || (dist <= best + tol && qp != nullptr &&
                                          md.mi < qp->master)))
                continue;
              best = dist;
              if (qp == nullptr)
                qp = &pool.add();
              qp->w = g.weight(i) * g.weight(j) * plane.frame.area_element(jac);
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
} // namespace meshtie
