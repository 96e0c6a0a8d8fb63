// The dual (biorthogonal) basis of a slave face (ties/mortar.h,
// make_dual_basis): on a fully covered Gauss-Lobatto face of degree p the
// weights D_i are positive and int psi_i phi_j = delta_ij D_j; with untied
// nodes the dual functions of the tied ones still sum to one; a face without
// coverage is reported singular.

#include <deal.II/base/quadrature_lib.h>

#include <deal.II/fe/fe_q.h>

#include <meshtie/ties/mortar.h>

#include <string>

#include "check.h"

using namespace meshtie;

int
main()
{
  for (unsigned int p = 1; p <= 8; ++p)
    {
      // the face shape functions of FE_Q(p) on Gauss-Lobatto points, a
      // skewed quadrilateral face of area J = 0.7 (constant Jacobian)
      const FE_Q<2>      fe(QGaussLobatto<1>(p + 1));
      const QGauss<2>    q(p + 2);
      const unsigned int nf = fe.n_dofs_per_cell();
      const double       J  = 0.7;
      FullMatrix<double> mc(nf, nf);
      for (unsigned int k = 0; k < q.size(); ++k)
        for (unsigned int i = 0; i < nf; ++i)
          for (unsigned int j = 0; j < nf; ++j)
            mc(i, j) += q.weight(k) * J * fe.shape_value(i, q.point(k)) *
                        fe.shape_value(j, q.point(k));
      std::vector<double> dc(nf, 0.);
      for (unsigned int k = 0; k < nf; ++k)
        for (unsigned int l = 0; l < nf; ++l)
          dc[k] += mc(l, k);
      double dmin = dc[0];
      for (const double d : dc)
        dmin = std::min(dmin, d);

      // all nodes tied: biorthogonality
      FaceDualBasis basis;
      const bool    ok =
        make_dual_basis(mc, dc, dc, std::vector<bool>(nf, true), basis);
      double worst = 0;
      for (unsigned int i = 0; i < nf; ++i)
        for (unsigned int j = 0; j < nf; ++j)
          {
            double v = 0; // int psi_i phi_j = sum_l a_il M_lj
            for (unsigned int l = 0; l < nf; ++l)
              v += basis.a(i, l) * mc(l, j);
            worst = std::max(worst, std::abs(v - (i == j ? dc[j] : 0.)) / J);
          }
      unit::check(ok && basis.act.size() == nf && basis.rem.empty() &&
                    dmin > 0 && worst < 1e-11,
                  "p = " + std::to_string(p) +
                    ": D_i > 0, int psi_i phi_j = delta_ij D_j");

      // node 0 untied (a Dirichlet condition): the tied dual functions sum to
      // one
      std::vector<bool> tied(nf, true);
      tied[0]              = false;
      const bool ok2       = make_dual_basis(mc, dc, dc, tied, basis);
      double     worst_sum = 0;
      for (unsigned int k = 0; k < q.size(); ++k)
        {
          const Point<2> &x       = q.point(k);
          double          removed = 0;
          for (const auto b : basis.rem)
            removed += fe.shape_value(b, x);
          double sum = 0;
          for (unsigned int i = 0; i < basis.act.size(); ++i)
            for (unsigned int l = 0; l < basis.act.size(); ++l)
              sum += basis.a(i, l) * (fe.shape_value(basis.act[l], x) +
                                      basis.gamma[l] * removed);
          worst_sum = std::max(worst_sum, std::abs(sum - 1));
        }
      unit::check(ok2 && basis.rem.size() == 1 && basis.act.size() == nf - 1 &&
                    worst_sum < 1e-10,
                  "p = " + std::to_string(p) +
                    ", one node untied: the dual functions sum to 1");
    }

  // no node tied: nothing to do; no coverage, or a single point of it: singular
  {
    FullMatrix<double>  mc(4, 4);
    std::vector<double> dc(4, 0.), d_full(4, 0.25);
    FaceDualBasis       basis;
    unit::check(
      make_dual_basis(mc, dc, d_full, std::vector<bool>(4, false), basis) &&
        basis.act.empty(),
      "no tied node: an empty basis");
    unit::check(
      !make_dual_basis(mc, dc, d_full, std::vector<bool>(4, true), basis),
      "a face with zero covered mass is singular");
    const double phi[4] = {0.4, 0.3, 0.2, 0.1};
    for (unsigned int i = 0; i < 4; ++i)
      for (unsigned int j = 0; j < 4; ++j)
        mc(i, j) = 1e-3 * phi[i] * phi[j];
    for (unsigned int i = 0; i < 4; ++i)
      dc[i] = 1e-3 * phi[i];
    unit::check(
      !make_dual_basis(mc, dc, d_full, std::vector<bool>(4, true), basis),
      "a face covered at one point (rank-one mass) is singular");
    for (unsigned int i = 0; i < 4; ++i)
      mc(i, i) += 1e-18;
    unit::check(
      !make_dual_basis(mc, dc, d_full, std::vector<bool>(4, true), basis),
      "a face covered by a sliver (nearly rank-one mass) is singular");
  }
  return unit::finish();
}
