#include <deal.II/base/mpi.h>

#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/lapack_full_matrix.h>

#include <meshtie/solvers/modal_solver.h>
#include <meshtie/system/rigid_modes.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "modal_pencil.h"

// What every eigen-solver of solvers/ shares: Rayleigh quotients and their
// residuals, Rayleigh-Ritz on a few vectors, the rigid motions deflated as
// exact modes, the finished modes sorted and normalised, the automatic
// shift.
namespace meshtie
{
  namespace modal
  {
    /**
     * Rayleigh quotient lambda of @p x and its residual ||K x - lambda M x||
     * relative to max(||K x||, scale ||M x||) (rigid modes have K x ~ 0).
     */
    std::pair<double, double>
    rayleigh_quotient(const Pencil &pencil, const Vec &x, const double scale)
    {
      Vec kx(x), mx(x);
      pencil.stiffness(kx, x);
      pencil.mass(mx, x);
      const double lambda = (x * kx) / (x * mx);
      const double k_norm = kx.l2_norm();
      kx.add(-lambda, mx);
      return {lambda,
              kx.l2_norm() / std::max({k_norm, scale * mx.l2_norm(), 1e-300})};
    }

    void
    finish_modes(const Pencil                              &pencil,
                 const ElasticSystem                       &system,
                 const std::vector<std::pair<double, Vec>> &rigid,
                 const std::vector<Vec>                    &ritz,
                 const unsigned int                         wanted,
                 ModalResults                              &res)
    {
      std::vector<std::pair<double, unsigned int>> order;
      std::vector<Vec>                             vectors;
      std::vector<double>                          residuals;
      const auto add = [&](const Vec &x, const double scale) {
        const auto [lambda, residual] = rayleigh_quotient(pencil, x, scale);
        residuals.push_back(residual);
        order.emplace_back(lambda, vectors.size());
        vectors.push_back(x);
      };
      // (the deflated modes' K x is the round-off of K: relative to lambda_max)
      for (const auto &r : rigid)
        add(r.second, res.lambda_max);
      for (const auto &x : ritz)
        add(x, std::abs(res.shift));
      std::sort(order.begin(), order.end());
      for (unsigned int k = 0; k < order.size(); ++k)
        {
          Vec x = vectors[order[k].second];
          system.constraints.distribute(x);
          const double scale = std::max(x.linfty_norm(), 1e-300);
          x /= scale;
          if (k >= wanted)
            {
              res.extra_modes.push_back(x);
              continue;
            }
          res.eigenvalues.push_back(order[k].first);
          res.modes.push_back(x);
          res.residuals.push_back(residuals[order[k].second]);
        }
    }

    std::vector<std::pair<double, std::vector<double>>>
    small_ritz(const LAPACKFullMatrix<double> &mr,
               const LAPACKFullMatrix<double> &kr,
               const double                    drop)
    {
      std::vector<std::pair<double, std::vector<double>>> result;
      const unsigned int                                  n = mr.m();
      // an M-orthonormal basis B = R Q L^-1/2 of the span (drop null
      // combinations)
      dealii::Vector<double>   mu;
      FullMatrix<double>       q;
      LAPACKFullMatrix<double> mcopy(mr);
      mcopy.compute_eigenvalues_symmetric(-1e300, 1e300, 0., mu, q);
      double mu_max = 0;
      for (unsigned int i = 0; i < mu.size(); ++i)
        mu_max = std::max(mu_max, mu[i]);
      std::vector<std::vector<double>> basis; // coefficients on the vectors
      for (unsigned int i = 0; i < mu.size(); ++i)
        if (mu[i] > drop * mu_max)
          {
            std::vector<double> c(n);
            for (unsigned int k = 0; k < n; ++k)
              c[k] = q(k, i) / std::sqrt(mu[i]);
            basis.push_back(c);
          }
      const unsigned int nb = basis.size();
      if (nb == 0)
        return result;
      LAPACKFullMatrix<double> kb(nb, nb);
      for (unsigned int a = 0; a < nb; ++a)
        for (unsigned int b = 0; b < nb; ++b)
          {
            double v = 0;
            for (unsigned int i = 0; i < n; ++i)
              for (unsigned int j = 0; j < n; ++j)
                v += basis[a][i] * kr(i, j) * basis[b][j];
            kb(a, b) = v;
          }
      dealii::Vector<double> theta;
      FullMatrix<double>     w;
      kb.compute_eigenvalues_symmetric(-1e300, 1e300, 0., theta, w);
      for (unsigned int t = 0; t < theta.size(); ++t)
        {
          // the Ritz vector's coefficients on the vectors, c = B w_t
          std::vector<double> c(n, 0.);
          for (unsigned int a = 0; a < nb; ++a)
            for (unsigned int i = 0; i < n; ++i)
              c[i] += basis[a][i] * w(a, t);
          result.emplace_back(theta[t], std::move(c));
        }
      return result;
    }

    /**
     * The rigid motions that are modes of the pencil: Rayleigh-Ritz on the
     * span of @p motions (M-orthonormalized), keeping the Ritz vectors with
     * |theta| <= 1e-12 lambda_max and ||K y - theta M y|| <= 1e-10 lambda_max
     * ||M y|| (exact null vectors, to round-off). A motion that the ties do
     * not reproduce (a gap tied without the offset correction) fails and is
     * left to the eigen-solver, which then finds a spurious low mode.
     */
    std::vector<std::pair<double, Vec>>
    exact_rigid_modes(const Pencil           &pencil,
                      const std::vector<Vec> &motions,
                      const double            lambda_max)
    {
      std::vector<std::pair<double, Vec>> result;
      const unsigned int                  n = motions.size();
      if (n == 0)
        return result;
      std::vector<Vec> km, mm;
      for (const auto &r : motions)
        {
          km.emplace_back(r);
          mm.emplace_back(r);
          pencil.stiffness(km.back(), r);
          pencil.mass(mm.back(), r);
        }
      LAPACKFullMatrix<double> mr(n, n), kr(n, n);
      for (unsigned int i = 0; i < n; ++i)
        for (unsigned int j = 0; j < n; ++j)
          {
            mr(i, j) = 0.5 * (motions[i] * mm[j] + motions[j] * mm[i]);
            kr(i, j) = 0.5 * (motions[i] * km[j] + motions[j] * km[i]);
          }
      for (const auto &[theta, c] : small_ritz(mr, kr, 1e-12))
        {
          Vec y(motions[0]), ky(km[0]), my(mm[0]);
          y  = 0;
          ky = 0;
          my = 0;
          for (unsigned int i = 0; i < n; ++i)
            {
              y.add(c[i], motions[i]);
              ky.add(c[i], km[i]);
              my.add(c[i], mm[i]);
            }
          ky.add(-theta, my);
          if (std::abs(theta) <= 1e-12 * lambda_max &&
              ky.l2_norm() <= 1e-10 * lambda_max * my.l2_norm())
            result.emplace_back(theta, y);
        }
      return result;
    }

    /** -1e-3 (pi c / L)^2 with the slowest longitudinal wave speed c and the
     * assembly size L. */
    double
    automatic_shift(const ElasticSystem &system)
    {
      double c2 = std::numeric_limits<double>::max();
      for (const auto &b : system.bodies)
        c2 = std::min(c2, b->material.youngs_modulus / b->material.density);
      const double length = 2 * assembly_extent(system).second;
      return -1e-3 * numbers::PI * numbers::PI * c2 / (length * length);
    }


    std::unique_ptr<Pencil>
    make_pencil(const ElasticSystem                  &system,
                const TrilinosWrappers::SparseMatrix *mass,
                const ModalParameters                &prm,
                const SolverParameters               &amg_prm,
                const SolverPlan                     &plan,
                const double                          inner_tolerance,
                ModalResults                         &res)
    {
      const bool direct = plan.modal_inner == SolverPlan::ModalInner::direct;
      const bool matrix_free = mass == nullptr;
      std::unique_ptr<Pencil> pencil;
      if (matrix_free)
        {
          auto mf = std::make_unique<MatrixFreePencil>(
            system, prm.lumped_mass, res.shift, amg_prm, plan, inner_tolerance);
          res.coarse_dofs = mf->coarse_dofs();
          // name the smoother the p-multigrid chose
          const auto at = res.inner_solver.find("p-multigrid");
          if (at != std::string::npos)
            res.inner_solver.insert(at + std::string("p-multigrid").size(),
                                    " (" + mf->smoother_description() + ")");
          pencil = std::move(mf);
        }
      else
        pencil =
          std::make_unique<AssembledPencil>(system,
                                            *mass,
                                            res.shift,
                                            direct ?
                                              AssembledPencil::Inner::direct :
                                              AssembledPencil::Inner::amg_cg,
                                            plan.modal_low_order_refined,
                                            amg_prm,
                                            inner_tolerance,
                                            res.inner_solver);
      return pencil;
    }
  } // namespace modal
} // namespace meshtie
