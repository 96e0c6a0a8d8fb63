// The modes of an enriched pencil from approximate ones: subspace iteration
// with Rayleigh-Ritz (improve_modes(), modal_solver.h), the solve of the
// modal error estimate at p + 1.
#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>

#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/lapack_full_matrix.h>

#include <meshtie/solvers/modal_solver.h>
#include <meshtie/solvers/solver_parameters.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>

#include "modal_pencil.h"

namespace meshtie
{
  namespace
  {
    using namespace modal;

    /**
     * Rayleigh-Ritz of the pencil on the span of @p v: the Ritz pairs,
     * ascending, the vectors M-orthonormal. Directions whose M-norm is below
     * 1e-10 of the largest (dependent combinations) are dropped. K and M are
     * applied once per vector, one product at a time (no stored products).
     */
    std::vector<std::pair<double, Vec>>
    rayleigh_ritz(const Pencil &pencil, const std::vector<Vec> &v)
    {
      const unsigned int                  n = v.size();
      std::vector<std::pair<double, Vec>> result;
      if (n == 0)
        return result;
      LAPACKFullMatrix<double> mr(n, n), kr(n, n);
      Vec                      product(v[0]);
      for (unsigned int j = 0; j < n; ++j)
        {
          pencil.mass(product, v[j]);
          for (unsigned int i = 0; i < n; ++i)
            mr(i, j) = v[i] * product;
          pencil.stiffness(product, v[j]);
          for (unsigned int i = 0; i < n; ++i)
            kr(i, j) = v[i] * product;
        }
      for (unsigned int i = 0; i < n; ++i)
        for (unsigned int j = 0; j < i; ++j)
          {
            mr(i, j) = mr(j, i) = 0.5 * (mr(i, j) + mr(j, i));
            kr(i, j) = kr(j, i) = 0.5 * (kr(i, j) + kr(j, i));
          }
      auto pairs = small_ritz(mr, kr, 1e-10);
      std::stable_sort(pairs.begin(),
                       pairs.end(),
                       [](const auto &x, const auto &y) {
                         return x.first < y.first;
                       });
      for (const auto &[theta, c] : pairs)
        {
          Vec y(v[0]);
          y = 0;
          for (unsigned int i = 0; i < n; ++i)
            y.add(c[i], v[i]);
          result.emplace_back(theta, std::move(y));
        }
      return result;
    }

  } // namespace

  namespace
  {
    using namespace modal;

    /**
     * The pencil of the subspace iteration, its inner solver named in
     * @p res: matrix-free, direct or AMG-CG as the modal analysis' own
     * solve, the corrections solved to 1e-2 of the residual (the Ritz values
     * bound the eigenvalues from above whatever the span, and their error is
     * the square of the span's: shipped CubeSat, matrix-free at p + 1, the
     * estimates agree to 4 digits with 1e-2, 1e-3 and 1e-5; 1430, 2532 and
     * 4363 CG iterations).
     */
    std::unique_ptr<Pencil>
    subspace_pencil(const ElasticSystem                  &system,
                    const TrilinosWrappers::SparseMatrix *mass,
                    const ModalParameters                &prm,
                    const SolverParameters               &amg_prm,
                    const SolverPlan                     &plan,
                    const std::string                    &purpose,
                    ModalResults                         &res)
    {
      const bool matrix_free = mass == nullptr;
      const bool direct = plan.modal_inner == SolverPlan::ModalInner::direct;
      res.inner_solver =
        matrix_free ?
          "matrix-free (CG with p-multigrid on the matrix-free K - sigma M)" :
        direct ? "direct (one Amesos_Mumps factorization of K - sigma M)" :
                 "AMG-CG (ML with the rigid-body modes on K - sigma M)";
      std::unique_ptr<Pencil> pencil =
        make_pencil(system, mass, prm, amg_prm, plan, 1e-2, res);
      // an inner solve to 1e-2 that needs hundreds of iterations means a
      // preconditioner that does not suit the cells (a box cut into 7800
      // slices of aspect 7800, p = 1 -> 2, 421k DoFs: 277 iterations and still
      // going, more than 15 minutes for an estimate): no estimate rather than
      // hours (a fuzz mutant that ran past its 900 s)
      // (the estimate's solve only, whose failure is a warning: purpose named)
      if (!purpose.empty())
        {
          pencil->max_inner_iterations = 300;
          pencil->slow_solve_message =
            "the inner solves of " + purpose +
            " converge too slowly: more than 300 CG "
            "iterations for a relative residual of 1e-2, where 5-40 are usual; the "
            "preconditioner does not suit these cells (very stretched or thin cells: check "
            "'Subdivisions' and the mesh)";
        }
      return pencil;
    }

    /**
     * Settled: no asked value (the first @p asked of @p ritz) moved by more
     * than 1 % of its descent from @p initial since @p previous (or by the
     * eigen-solver's tolerance squared, relative); every asked value there.
     */
    bool
    subspace_settled(const std::vector<std::pair<double, Vec>> &ritz,
                     const std::vector<double>                 &initial,
                     const std::vector<double>                 &previous,
                     const unsigned int                         asked,
                     const double                               tolerance)
    {
      bool settled = ritz.size() >= asked;
      for (unsigned int j = 0; j < asked && j < ritz.size(); ++j)
        {
          const double change  = std::abs(previous[j] - ritz[j].first);
          const double descent = std::abs(initial[j] - ritz[j].first);
          if (change > std::max(1e-2 * descent,
                                1e-3 * tolerance * std::abs(ritz[j].first)))
            settled = false;
        }
      return settled;
    }
  } // namespace

  ModalResults
  improve_modes(const ElasticSystem                  &system,
                const TrilinosWrappers::SparseMatrix *mass,
                const ModalParameters                &prm,
                const SolverParameters               &amg_prm,
                const SolverPlan                     &plan,
                const std::vector<Vec>               &rigid_motions,
                const std::vector<Vec>               &start,
                const std::string                    &purpose)
  {
    // models the dense path solves whole (exactly, in a moment) go there
    if (mass != nullptr && plan.dense_by_size)
      return solve_modes(
        system, mass, prm, amg_prm, plan, rigid_motions, purpose);

    ModalResults res;
    res.method = "subspace iteration";
    res.shift  = std::isnan(prm.shift) ? automatic_shift(system) : prm.shift;
    Timer                         timer(system.comm, true);
    const std::unique_ptr<Pencil> pencil =
      subspace_pencil(system, mass, prm, amg_prm, plan, purpose, res);
    res.lambda_max         = pencil->lambda_max();
    res.factorization_time = timer.wall_time();
    timer.restart();

    const auto rigid =
      exact_rigid_modes(*pencil, rigid_motions, res.lambda_max);
    res.n_deflated = rigid.size();
    Vec mr(system.dof_map.locally_owned, system.comm);
    // constrained entries 0, M-orthogonal to the deflated rigid modes
    auto clean = [&](Vec &x) {
      for (const auto i : system.dof_map.locally_owned)
        if (system.constraints.is_constrained(i))
          x(i) = 0.;
      x.compress(VectorOperation::insert);
      for (const auto &r : rigid)
        {
          pencil->mass(mr, r.second);
          x.add(-(x * mr), r.second);
        }
    };
    std::vector<Vec> block;
    for (const auto &x : start)
      {
        block.push_back(x);
        clean(block.back());
      }
    auto ritz = rayleigh_ritz(*pencil, block);
    // the asked modes of the block (the rest are guards)
    const unsigned int asked =
      prm.n_modes > rigid.size() ?
        std::min<unsigned int>(prm.n_modes - rigid.size(), ritz.size()) :
        0;
    std::vector<double> initial, previous;
    for (const auto &r : ritz)
      initial.push_back(r.first);
    previous = initial;
    const Epetra_Map map =
      system.dof_map.locally_owned.make_trilinos_map(system.comm, false);
    const auto        t0          = std::chrono::steady_clock::now();
    double            last_report = 0;
    const std::string of =
      purpose.empty() ? std::string() : " (" + purpose + ")";
    constexpr unsigned int max_steps = 10;
    res.subspace_converged           = false;
    Vec kx(mr), mx(mr);
    for (unsigned int step = 1; step <= max_steps && !ritz.empty(); ++step)
      {
        const unsigned int n = ritz.size();
        MV                 residual(map, n), correction(map, n);
        for (unsigned int j = 0; j < n; ++j)
          {
            pencil->stiffness(kx, ritz[j].second);
            pencil->mass(mx, ritz[j].second);
            kx.add(-ritz[j].first, mx);
            copy_column(residual, j, kx);
          }
        pencil->solve(residual, correction);
        block.clear();
        for (unsigned int j = 0; j < n; ++j)
          {
            copy_column(kx, correction, j);
            block.push_back(ritz[j].second);
            block.back().add(-1., kx);
            clean(block.back());
          }
        ritz         = rayleigh_ritz(*pencil, block);
        res.restarts = step;
        res.operator_applications += n;
        const bool settled =
          subspace_settled(ritz, initial, previous, asked, prm.tolerance);
        previous.clear();
        for (const auto &r : ritz)
          previous.push_back(r.first);
        const double t =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0)
            .count();
        if (amg_prm.progress_interval > 0 &&
            t - last_report >= amg_prm.progress_interval &&
            Utilities::MPI::this_mpi_process(system.comm) == 0)
          {
            last_report = t;
            std::cout << "  eigen-solve subspace iteration" << of << ": step "
                      << step << ", " << n << " vectors, " << std::fixed
                      << std::setprecision(0) << t << " s" << std::defaultfloat
                      << std::setprecision(6) << std::endl;
          }
        if (settled)
          {
            res.subspace_converged = true;
            break;
          }
      }
    res.subspace_steps   = res.restarts;
    res.inner_iterations = pencil->inner_iterations;
    res.eigen_time       = timer.wall_time();

    std::vector<Vec> vectors;
    for (const auto &r : ritz)
      vectors.push_back(r.second);
    finish_modes(*pencil, system, rigid, vectors, prm.n_modes, res);
    return res;
  }
} // namespace meshtie
