#include <deal.II/base/array_view.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/lac/full_matrix.h>

#include <meshtie/ties/mortar.h>
#include <meshtie/ties/mortar_geometry.h>

#include <array>
#include <cmath>
#include <limits>

namespace meshtie
{
  MortarIntegrator::MortarIntegrator(
    const MasterSurface                 &surface_,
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
  MortarIntegrator::face_nodes(const unsigned int degree,
                               const unsigned int face_no) const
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

  /**
   * The quadrature points of one slave face, in storage reused from face
   * to face (the vectors inside keep their memory).
   */
  bool
  make_dual_basis(const FullMatrix<double>  &mc,
                  const std::vector<double> &dc,
                  const std::vector<double> &d_full,
                  const std::vector<bool>   &tied_nodes,
                  FaceDualBasis             &basis)
  {
    const unsigned int nf = tied_nodes.size();
    basis.act.clear();
    basis.rem.clear();
    for (unsigned int j = 0; j < nf; ++j)
      (tied_nodes[j] ? basis.act : basis.rem).push_back(j);
    const std::vector<unsigned int> &act = basis.act, &rem = basis.rem;
    const unsigned int               na = act.size();
    if (na == 0)
      return true;
    // untied shape functions are given to the tied ones: phi_l + gamma_l sum_b
    // phi_b
    double sum_full = 0;
    for (const auto l : act)
      sum_full += d_full[l];
    basis.gamma.resize(na);
    for (unsigned int l = 0; l < na; ++l)
      basis.gamma[l] = rem.empty() ? 0. : d_full[act[l]] / sum_full;
    FullMatrix<double> n_mat(na, na);
    for (unsigned int l = 0; l < na; ++l)
      for (unsigned int k = 0; k < na; ++k)
        {
          double v = mc(act[l], act[k]);
          for (const auto b : rem)
            v += basis.gamma[l] * mc(b, act[k]);
          n_mat(l, k) = v;
        }
    // a = D N^-1; a nearly singular N (a sliver of coverage) leaves the
    // face out for these DoFs (each face's equation is consistent on its own)
    FullMatrix<double> n_inv(na, na);
    n_inv.invert(n_mat);
    // (an exactly singular N gives an inverse of inf and NaN, whose norm
    // hides them: look at the entries)
    for (unsigned int i = 0; i < na; ++i)
      for (unsigned int l = 0; l < na; ++l)
        if (!std::isfinite(n_inv(i, l)))
          return false;
    const double rcond = 1. / (n_mat.l1_norm() * n_inv.l1_norm());
    if (!(rcond > 1e-12))
      return false;
    // (the explicit inverse of a small, nearly rank-deficient N can be
    // garbage of moderate norm, which the estimate above misses: check that
    // it is an inverse)
    for (unsigned int i = 0; i < na; ++i)
      for (unsigned int l = 0; l < na; ++l)
        {
          double r = (i == l ? -1. : 0.);
          for (unsigned int k = 0; k < na; ++k)
            r += n_mat(i, k) * n_inv(k, l);
          if (!(std::abs(r) < 1e-6))
            return false;
        }
    basis.a.reinit(na, na);
    for (unsigned int i = 0; i < na; ++i)
      for (unsigned int l = 0; l < na; ++l)
        basis.a(i, l) = dc[act[i]] * n_inv(i, l);
    return true;
  }

  namespace
  {
    /**
     * The amplification of each tied node's dual function on the covered
     * part of the face, int |psi_i| / int_face phi_i: the row of node i sums
     * to its weight D_i, and this ratio is how much larger the sum of its
     * coefficients' magnitudes is (a sliver of coverage gives large dual
     * functions of opposite signs whose round-off breaks the exact
     * reproduction of rigid motions). Returns the worst node's position in
     * `act` and its ratio.
     */
    std::pair<unsigned int, double>
    worst_amplification(const ArrayView<const MortarPoint> &points,
                        const FaceDualBasis                &basis,
                        const std::vector<double>          &d_full)
    {
      const std::vector<unsigned int> &act = basis.act, &rem = basis.rem;
      const unsigned int               na = act.size();
      std::vector<double>              l1(na, 0.);
      for (const auto &qp : points)
        {
          double removed = 0;
          for (const auto b : rem)
            removed += qp.phi[b];
          for (unsigned int i = 0; i < na; ++i)
            {
              double psi = 0;
              for (unsigned int l = 0; l < na; ++l)
                psi +=
                  basis.a(i, l) * (qp.phi[act[l]] + basis.gamma[l] * removed);
              l1[i] += std::abs(psi) * qp.w;
            }
        }
      std::pair<unsigned int, double> worst(0, 0.);
      for (unsigned int i = 0; i < na; ++i)
        {
          const double r = l1[i] / d_full[act[i]];
          if (!(r <= worst.second))
            worst = {i, r};
        }
      return worst;
    }
  } // namespace

  void
  MortarIntegrator::stable_dual_basis(
    const ArrayView<const MortarPoint> &points,
    const FullMatrix<double>           &mc,
    const std::vector<double>          &dc,
    const std::vector<double>          &d_full,
    std::vector<bool>                  &tied_nodes,
    FaceDualBasis                      &basis,
    MortarFaceResult                   &result) const
  {
    // A tied node whose dual function on this face is ill-conditioned (its
    // shape function barely covered) is left out of this face's equations:
    // its shape function is given to the tied ones like an untied node's,
    // which keeps the face's equations exact for rigid and linear fields;
    // the node keeps the rows of its other faces (or stays free, reported).
    // The limit: a fully or partly covered Gauss-Lobatto face of degree
    // p <= 8 amplifies by at most 18 (4.24^2 at p = 8, partial coverage
    // cut at a node; 14 is the largest of the test suite), a sliver of
    // coverage by 1e5 (the CubeSat at mixed orders), whose round-off lost
    // the rigid modes.
    constexpr double limit = 100;
    while (true)
      {
        unsigned int drop = numbers::invalid_unsigned_int;
        if (make_dual_basis(mc, dc, d_full, tied_nodes, basis))
          {
            if (basis.act.empty())
              return;
            const auto worst = worst_amplification(points, basis, d_full);
            if (worst.second <= limit)
              return;
            drop = basis.act[worst.first];
          }
        else
          {
            // singular N: the least covered node goes first
            double least = std::numeric_limits<double>::max();
            for (const auto j : basis.act)
              if (dc[j] / d_full[j] < least)
                {
                  least = dc[j] / d_full[j];
                  drop  = j;
                }
          }
        tied_nodes[drop] = false;
        ++result.unstable_nodes;
      }
  }

  MortarFaceResult
  MortarIntegrator::integrate(
    const MasterFace                             &slave,
    const std::vector<unsigned int>              &candidates,
    const std::vector<bool>                      &tied,
    std::map<types::global_dof_index, MortarRow> &rows) const
  {
    MortarFaceResult                 result;
    const FE_Q<3>                   &fs = fe(slave.degree);
    const std::vector<unsigned int> &fn =
      face_nodes(slave.degree, slave.face_no);
    const SlaveFacePlane plane(surface.evaluator(slave.degree),
                               fs,
                               slave,
                               fn,
                               is_affine_face(fs, slave, fn));

    // the candidate master faces that face the slave face, then the
    // quadrature points of the covered part of the slave face
    const std::vector<AffineFaceMap> masters =
      facing_masters(plane, candidates);
    thread_local std::vector<MortarPoint> storage;
    PointPool                             pool{storage};
    if (element_based)
      element_points(slave, plane, masters, result, pool);
    else
      {
        // the slave outline (one piece per edge, as the corners give it)
        const std::vector<Point2> slave_poly =
          plane.outline(plane.ev, slave.points, slave.face_no, 1);
        for (const auto &md : masters)
          segment_points(slave, plane, slave_poly, md, result, pool);
      }
    if (pool.size == 0)
      return result;
    const ArrayView<const MortarPoint> points(storage.data(), pool.size);

    // full-face integrals of the face shape functions (Gauss, exact for flat
    // faces); only for faces that overlap a master face
    const unsigned int  nf = fn.size();
    std::vector<double> d_full(nf, 0.), phis;
    {
      const QGauss<1> g(slave.degree + 2);
      for (unsigned int i = 0; i < g.size(); ++i)
        for (unsigned int j = 0; j < g.size(); ++j)
          {
            const Point<3> xi = plane.frame.unit(g.point(i)[0], g.point(j)[0]);
            Tensor<1, 3>   x;
            Tensor<2, 3>   jac;
            evaluate_geometry(
              plane.ev, slave.points, plane.origin, xi, x, jac, phis);
            const double w =
              g.weight(i) * g.weight(j) * plane.frame.area_element(jac);
            result.face_area += w;
            for (unsigned int k = 0; k < nf; ++k)
              d_full[k] += w * phis[fn[k]];
          }
    }
    add_rows(slave, points, d_full, tied, result, rows);
    return result;
  }

  void
  MortarIntegrator::add_rows(
    const MasterFace                             &slave,
    const ArrayView<const MortarPoint>           &points,
    const std::vector<double>                    &d_full,
    const std::vector<bool>                      &tied,
    MortarFaceResult                             &result,
    std::map<types::global_dof_index, MortarRow> &rows) const
  {
    const unsigned int               ns = fe(slave.degree).n_dofs_per_cell();
    const std::vector<unsigned int> &fn =
      face_nodes(slave.degree, slave.face_no);
    const unsigned int nf = fn.size();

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
    FaceDualBasis     basis;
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
        std::vector<bool> tied_nodes(tied.begin() + c0 * nf,
                                     tied.begin() + (c0 + 1) * nf);
        stable_dual_basis(points, mc, dc, d_full, tied_nodes, basis, result);
        const std::vector<unsigned int> &act = basis.act, &rem = basis.rem;
        const unsigned int               na = act.size();
        if (na == 0)
          continue;
        const FullMatrix<double>  &a     = basis.a;
        const std::vector<double> &gamma = basis.gamma;
        // dense sums per master face, put into the rows once per face
        const unsigned int                          nc = comps.size();
        std::map<unsigned int, std::vector<double>> master_sums;
        std::vector<double>       removed_sums(na * nc * rem.size(), 0.);
        std::vector<Tensor<1, 3>> moments(na * nc);
        std::vector<double>       psi(na);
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
            const unsigned int   nsm  = qp.values.size();
            const Tensor<1, 3>  &r    = qp.offset;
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
                      sums[((i * nc + ci) * 3 + c) * nsm + k] +=
                        psi[i] * qp.w * v;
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
            row_of[i * nc + ci] =
              &rows[slave.dofs[comps[ci] * ns + fn[act[i]]]];
        for (const auto &ms : master_sums)
          {
            const MasterFace  &mf  = surface.faces[ms.first];
            const unsigned int nsm = mf.dofs.size() / 3;
            for (unsigned int i = 0; i < na * nc; ++i)
              {
                MortarRow    &row = *row_of[i];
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
                row.entries.emplace_back(
                  slave.dofs[comps[ci] * ns + fn[rem[bi]]],
                  -removed_sums[(i * nc + ci) * rem.size() + bi]);
              row.d += dc[act[i]];
              row.d_full += d_full[act[i]];
            }
      }
  }
} // namespace meshtie
