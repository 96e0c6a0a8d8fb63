#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>

#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/lapack_full_matrix.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/memory_estimate.h>
#include <meshtie/solvers/modal_solver.h>
#include <meshtie/solvers/solver_parameters.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/matrix_free_operator.h>
#include <meshtie/system/rigid_modes.h>

#include <AnasaziBasicEigenproblem.hpp>
#include <AnasaziBlockKrylovSchurSolMgr.hpp>
#include <AnasaziEpetraAdapter.hpp>
#include <AnasaziLOBPCGSolMgr.hpp>
#include <Epetra_MultiVector.h>
#include <Epetra_Operator.h>

#include <cmath>
#include <sstream>

#include "modal_pencil.h"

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

  } // namespace modal

  namespace
  {
    using namespace modal;

    /**
     * Small models: all modes of K_ff x = lambda M_ff x on the free DoFs by
     * LAPACK (dense, on rank 0), the @p wanted lowest returned as vectors on
     * all DoFs (constrained entries 0). Krylov methods cannot serve a model
     * whose free DoFs are not many more than the modes asked for (the basis
     * exhausts the space and the orthogonalization never ends).
     */
    std::vector<std::pair<double, TrilinosWrappers::MPI::Vector>>
    dense_modes(const ElasticSystem                  &system,
                const TrilinosWrappers::SparseMatrix &mass,
                const unsigned int                    wanted)
    {
      const MPI_Comm comm = system.comm;
      // the free DoFs, numbered 0..n-1 in global order
      std::vector<types::global_dof_index> mine;
      for (const auto i : system.dof_map.locally_owned)
        if (!system.constraints.is_constrained(i))
          mine.push_back(i);
      std::vector<types::global_dof_index> free;
      for (const auto &list : Utilities::MPI::all_gather(comm, mine))
        free.insert(free.end(), list.begin(), list.end());
      std::sort(free.begin(), free.end());
      const unsigned int                              n = free.size();
      std::map<types::global_dof_index, unsigned int> index_of;
      for (unsigned int k = 0; k < n; ++k)
        index_of[free[k]] = k;
      // entries (row, column, K, M) of the owned free rows
      std::vector<double> entries;
      for (const auto i : mine)
        {
          std::map<types::global_dof_index, std::pair<double, double>> row;
          for (auto it = system.matrix.begin(i); it != system.matrix.end(i);
               ++it)
            row[it->column()].first += it->value();
          for (auto it = mass.begin(i); it != mass.end(i); ++it)
            row[it->column()].second += it->value();
          for (const auto &e : row)
            {
              const auto c = index_of.find(e.first);
              if (c == index_of.end())
                continue;
              entries.insert(entries.end(),
                             {double(index_of[i]),
                              double(c->second),
                              e.second.first,
                              e.second.second});
            }
        }
      const auto          all = Utilities::MPI::gather(comm, entries, 0);
      std::vector<double> values(wanted, 0.),
        shapes(static_cast<std::size_t>(wanted) * n, 0.);
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        {
          LAPACKFullMatrix<double> k(n, n), m(n, n);
          for (const auto &list : all)
            for (std::size_t e = 0; e + 3 < list.size(); e += 4)
              {
                k(static_cast<unsigned int>(list[e]),
                  static_cast<unsigned int>(list[e + 1])) += list[e + 2];
                m(static_cast<unsigned int>(list[e]),
                  static_cast<unsigned int>(list[e + 1])) += list[e + 3];
              }
          std::vector<Vector<double>> vectors(n, Vector<double>(n));
          k.compute_generalized_eigenvalues_symmetric(m, vectors);
          std::vector<std::pair<double, unsigned int>> order;
          for (unsigned int j = 0; j < n; ++j)
            order.emplace_back(k.eigenvalue(j).real(), j);
          std::sort(order.begin(), order.end());
          for (unsigned int j = 0; j < wanted; ++j)
            {
              values[j] = order[j].first;
              for (unsigned int r = 0; r < n; ++r)
                shapes[static_cast<std::size_t>(j) * n + r] =
                  vectors[order[j].second][r];
            }
        }
      values = Utilities::MPI::broadcast(comm, values, 0);
      shapes = Utilities::MPI::broadcast(comm, shapes, 0);
      std::vector<std::pair<double, TrilinosWrappers::MPI::Vector>> result;
      for (unsigned int j = 0; j < wanted; ++j)
        {
          TrilinosWrappers::MPI::Vector x(system.dof_map.locally_owned, comm);
          for (const auto i : mine)
            x(i) = shapes[static_cast<std::size_t>(j) * n + index_of[i]];
          x.compress(VectorOperation::insert);
          result.emplace_back(values[j], x);
        }
      return result;
    }
    /** 'Inner solver = auto' factorizes K - sigma M up to this many DoFs (3e5).
     */
    constexpr auto direct_dof_limit =
      static_cast<types::global_dof_index>(modal_direct_dof_limit);
  } // namespace

  bool
  modal_matrix_free(const ElasticSystem   &system,
                    const ModalParameters &prm,
                    std::string           &why)
  {
    if (prm.inner_solver == "matrix-free")
      {
        why = "'Inner solver = matrix-free'";
        return true;
      }
    if (prm.inner_solver != "auto")
      return false;
    if (system.dof_map.n_dofs() <= direct_dof_limit)
      {
        why =
          "at most 3e5 DoFs: one factorization of K - sigma M is the fastest";
        return false;
      }
    if (system.any_mixed())
      {
        why =
          "a body has the mixed u-p formulation, which the matrix-free operator does not";
        return false;
      }
    why = "more than 3e5 DoFs: a factorization would need tens of GB";
    return true;
  }

  ModalResults
  solve_modes(const ElasticSystem                  &system,
              const TrilinosWrappers::SparseMatrix *mass,
              const ModalParameters                &prm,
              const SolverParameters               &amg_prm,
              const std::vector<Vec>               &rigid_motions,
              const std::string                    &purpose)
  {
    ModalResults res;
    res.shift = std::isnan(prm.shift) ? automatic_shift(system) : prm.shift;

    // what the model can give: one mode per free (unconstrained) DoF
    types::global_dof_index n_free = 0;
    for (const auto i : system.dof_map.locally_owned)
      if (!system.constraints.is_constrained(i))
        ++n_free;
    n_free = Utilities::MPI::sum(n_free, system.comm);
    MESHTIE_REQUIRE(
      n_free > 0,
      "subsection 'Modal analysis': every DoF of the model is fixed or tied, so it "
      "has no natural modes. Free some boundaries.");
    MESHTIE_REQUIRE(prm.n_modes <= n_free,
                    "subsection 'Modal analysis': 'Number of modes' is " +
                      std::to_string(prm.n_modes) +
                      ", but the model has only " + std::to_string(n_free) +
                      " free DoFs (one mode each). Ask for at most " +
                      std::to_string(n_free) + " modes, or refine the mesh.");
    // the Krylov basis below must be smaller than the free DoFs; small models
    // (automatic choice) or models too small for the basis go dense (every
    // eigenpair: 8.1 s at 1404 free DoFs, where Krylov-Schur with MUMPS takes
    // a fraction of a second, so only up to 400)
    const unsigned int krylov_basis =
      prm.n_blocks > 0 ?
        prm.n_blocks * prm.block_size :
        prm.block_size *
          std::max(3u,
                   (2 * (prm.n_modes + std::max(4u, prm.n_modes / 4)) +
                    prm.block_size - 1) /
                       prm.block_size +
                     1);
    const bool matrix_free = mass == nullptr;
    if ((prm.inner_solver == "auto" && n_free <= 400) ||
        (prm.n_blocks == 0 && krylov_basis >= n_free))
      {
        MESHTIE_REQUIRE(
          !matrix_free,
          "subsection 'Modal analysis': the model has only " +
            std::to_string(n_free) +
            " free DoFs, too few for a Krylov basis of " +
            std::to_string(krylov_basis) +
            " vectors; such models take every mode from a dense solve of the "
            "assembled matrices, which 'Inner solver = matrix-free' does not "
            "have. Set 'Inner solver = auto'.");
        // dense: exact for small models, where a Krylov basis would exhaust the
        // space
        res.inner_solver = "none (dense LAPACK eigen-solver)";
        res.shift        = 0;
        res.dense        = true;
        res.n_free       = n_free;
        // what a dense solve has no use for, where the input chose it
        if (prm.n_blocks > 0)
          res.unused_entries.push_back("'Number of blocks' = " +
                                       std::to_string(prm.n_blocks));
        if (prm.method != "auto")
          res.unused_entries.push_back("'Eigen-solver' = " + prm.method);
        if (std::isfinite(prm.shift))
          res.unused_entries.push_back("'Shift' = " + num(prm.shift));
        AssembledPencil pencil(system,
                               *mass,
                               0.,
                               AssembledPencil::Inner::none,
                               amg_prm,
                               0.,
                               res.inner_solver);
        res.lambda_max = pencil.lambda_max();
        Timer timer(system.comm, true);
        // (and a few more, the guards of a subspace iteration from these modes)
        const unsigned int computed = std::min<types::global_dof_index>(
          n_free, prm.n_modes + std::max(4u, prm.n_modes / 4));
        const auto modes = dense_modes(system, *mass, computed);
        res.eigen_time   = timer.wall_time();
        // residuals relative to the largest asked mode's scale (rigid modes
        // have K x ~ 0)
        const double top = std::abs(modes[prm.n_modes - 1].first);
        for (unsigned int k = 0; k < modes.size(); ++k)
          {
            Vec x = modes[k].second;
            if (k >= prm.n_modes)
              {
                system.constraints.distribute(x);
                x /= std::max(x.linfty_norm(), 1e-300);
                res.extra_modes.push_back(x);
                continue;
              }
            const auto [lambda, residual] = rayleigh_quotient(pencil, x, top);
            res.residuals.push_back(residual);
            system.constraints.distribute(x);
            x /= std::max(x.linfty_norm(), 1e-300);
            res.eigenvalues.push_back(lambda);
            res.modes.push_back(x);
          }
        return res;
      }
    const bool direct =
      !matrix_free && (prm.inner_solver == "direct" ||
                       (prm.inner_solver == "auto" &&
                        system.dof_map.n_dofs() <= direct_dof_limit));
    // LOBPCG iterates on K x = lambda M x with a preconditioner of K - sigma
    // M, no inner solves: for the iterative inner solvers
    MESHTIE_REQUIRE(
      !(direct && prm.method == "LOBPCG"),
      "subsection 'Modal analysis': 'Eigen-solver = LOBPCG' needs a "
      "preconditioner of K - sigma M, which the direct inner solver (" +
        std::string(prm.inner_solver == "auto" ? "the automatic choice up to "
                                                 "3e5 DoFs" :
                                                 "'Inner solver = direct'") +
        ") does not give. Set 'Inner solver = matrix-free' or 'AMG-CG', or "
        "'Eigen-solver = auto'.");
    const bool lobpcg            = !direct && (prm.method == "LOBPCG" ||
                                    (prm.method == "auto" && matrix_free));
    res.method                   = lobpcg ? "LOBPCG" : "Krylov-Schur";
    const bool   automatic       = prm.inner_solver == "auto";
    const double inner_tolerance = 1e-3 * prm.tolerance;
    if (lobpcg)
      res.inner_solver =
        std::string("none (LOBPCG preconditioned by ") +
        (matrix_free ?
           "p-multigrid on the matrix-free K - sigma M; no matrix of the "
           "system's size" :
           "ML with the rigid-body modes on K - sigma M") +
        (matrix_free && automatic ?
           ", chosen for > 3e5 DoFs: a factorization would need "
           "tens of GB)" :
           ")");
    else
      res.inner_solver =
        direct ?
          std::string(
            "direct (one Amesos_Mumps factorization of K - sigma M reused by "
            "every step") +
            (automatic ? ", chosen for <= 3e5 DoFs)" : ")") :
        matrix_free ?
          std::string(
            "matrix-free (CG with p-multigrid on the matrix-free K - sigma M, "
            "to 1e-3 of the tolerance; no matrix of the system's size)") :
          std::string(
            "AMG-CG (ML with the rigid-body modes on K - sigma M, to 1e-3 of "
            "the tolerance") +
            (automatic ?
               ", chosen for > 3e5 DoFs with a mixed u-p body: a "
               "factorization would need tens of GB, the matrix-free operator "
               "has no pressure)" :
               ")");
    Timer                   timer(system.comm, true);
    std::unique_ptr<Pencil> pencil;
    if (matrix_free)
      {
        auto mf = std::make_unique<MatrixFreePencil>(
          system, prm.lumped_mass, res.shift, amg_prm, inner_tolerance);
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
                                          amg_prm,
                                          inner_tolerance,
                                          res.inner_solver);
    res.lambda_max = pencil->lambda_max();
    const Epetra_Map map =
      system.dof_map.locally_owned.make_trilinos_map(system.comm, false);
    auto op_k = Teuchos::rcp(
      new PencilOperator(*pencil, map, PencilOperator::What::stiffness));
    auto op_si = Teuchos::rcp(
      new PencilOperator(*pencil, map, PencilOperator::What::shift_invert));
    auto op_m = Teuchos::rcp(
      new PencilOperator(*pencil, map, PencilOperator::What::mass));
    auto op_p = Teuchos::rcp(
      new PencilOperator(*pencil, map, PencilOperator::What::preconditioner));
    res.factorization_time = timer.wall_time();
    timer.restart();
    const std::string of =
      purpose.empty() ? std::string() : " (" + purpose + ")";
    if (lobpcg)
      op_k->report_progress(amg_prm.progress_interval,
                            "LOBPCG" + of + ":",
                            "applications of K");
    else
      op_si->report_progress(amg_prm.progress_interval,
                             "Krylov-Schur" + of + ":",
                             "applications of (K - sigma M)^-1 M");

    // the rigid motions that are exact modes: deflated, reported first
    const auto rigid =
      exact_rigid_modes(*pencil, rigid_motions, res.lambda_max);
    res.n_deflated = rigid.size();

    // a few more modes than asked for: clustered (nearly repeated) eigenvalues
    // are otherwise easily missed by a single-vector Krylov basis
    const unsigned int wanted = prm.n_modes;
    const unsigned int elastic =
      wanted > rigid.size() ? wanted - rigid.size() : 1;
    const unsigned int nev        = elastic + std::max(4u, elastic / 4);
    const unsigned int block_size = prm.block_size;
    const unsigned int n_blocks =
      prm.n_blocks > 0 ?
        prm.n_blocks :
        std::max(3u, (2 * nev + block_size - 1) / block_size + 1);
    MESHTIE_REQUIRE(n_blocks * block_size >= nev + block_size,
                    "subsection 'Modal analysis': 'Number of blocks' = " +
                      std::to_string(n_blocks) + " with 'Block size' = " +
                      std::to_string(block_size) + " gives a Krylov basis of " +
                      std::to_string(n_blocks * block_size) +
                      " vectors, too few for the " + std::to_string(nev) +
                      " modes computed (the asked ones and a few more" +
                      (rigid.empty() ?
                         std::string() :
                         ", less the " + std::to_string(rigid.size()) +
                           " rigid-body modes known exactly") +
                      "): it needs at least " +
                      std::to_string((nev + 2 * block_size - 1) / block_size) +
                      " blocks. Raise it or set 0 (automatic).");
    MESHTIE_REQUIRE(
      n_blocks * block_size + rigid.size() < n_free,
      "subsection 'Modal analysis': the Krylov basis ('Number of blocks' x 'Block "
      "size' = " +
        std::to_string(n_blocks * block_size) +
        ") must be smaller than the model's " + std::to_string(n_free) +
        " free DoFs. Lower 'Number of blocks' or set it to 0 (automatic).");
    // LOBPCG: one block of all the computed modes and a third more (fewer
    // iterations; measured on the split cube: block 24 for 18 modes 24
    // iterations, block 18 38)
    const unsigned int lobpcg_block = nev + (nev + 2) / 3;
    const unsigned int start_size   = lobpcg ? lobpcg_block : block_size;
    auto               start        = Teuchos::rcp(new MV(map, start_size));
    start->Random();
    const auto first = system.dof_map.locally_owned.n_elements() > 0 ?
                         system.dof_map.locally_owned.nth_index_in_set(0) :
                         0;
    for (int i = 0; i < start->MyLength(); ++i)
      if (system.constraints.is_constrained(first + i))
        for (unsigned int j = 0; j < start_size; ++j)
          (*start)[j][i] = 0.;

    auto problem = Teuchos::rcp(new Anasazi::BasicEigenproblem<double, MV, OP>(
      lobpcg ? op_k : op_si, op_m, start));
    problem->setHermitian(true);
    problem->setNEV(nev);
    if (lobpcg)
      problem->setPrec(op_p);
    if (!rigid.empty())
      {
        // M-orthonormal (Rayleigh-Ritz vectors of an M-orthonormal basis)
        auto aux = Teuchos::rcp(new MV(map, rigid.size()));
        for (unsigned int j = 0; j < rigid.size(); ++j)
          copy_column(*aux, j, rigid[j].second);
        problem->setAuxVecs(aux);
      }
    AssertThrow(problem->setProblem(),
                ExcMessage("Anasazi rejected the eigenproblem"));
    Teuchos::ParameterList list;
    list.set("Convergence Tolerance", prm.tolerance);
    list.set("Verbosity", static_cast<int>(Anasazi::Errors));
    Anasazi::ReturnType ret;
    if (lobpcg)
      {
        list.set("Which", "SR");
        list.set("Block Size", static_cast<int>(lobpcg_block));
        list.set("Maximum Iterations", static_cast<int>(10 * prm.max_restarts));
        list.set("Use Locking", true);
        list.set("Full Ortho", true);
        Anasazi::LOBPCGSolMgr<double, MV, OP> manager(problem, list);
        ret          = manager.solve();
        res.restarts = manager.getNumIters();
      }
    else
      {
        list.set("Which", "LM");
        list.set("Block Size", static_cast<int>(block_size));
        list.set("Num Blocks", static_cast<int>(n_blocks));
        list.set("Maximum Restarts", static_cast<int>(prm.max_restarts));
        // keep one more Ritz vector per converged one at a restart (as ARPACK
        // does): with the fixed nev a cut through a close pair (2777.733 /
        // 2777.834 Hz on the split cube) stalled for 700 iterations
        list.set("Dynamic Extra NEV", true);
        Anasazi::BlockKrylovSchurSolMgr<double, MV, OP> manager(problem, list);
        ret          = manager.solve();
        res.restarts = manager.getNumIters();
      }
    const auto &op            = lobpcg ? op_k : op_si;
    res.operator_applications = op->applications;
    res.inner_iterations      = pencil->inner_iterations;
    const auto &solution      = problem->getSolution();
    if (ret != Anasazi::Converged || solution.numVecs < static_cast<int>(nev))
      {
        std::ostringstream o;
        o << "the eigen-solver (" << res.method
          << ") did not converge: " << solution.numVecs << " of " << nev
          << " modes after " << res.restarts << " iterations (tolerance "
          << prm.tolerance << "). Raise 'Maximum restarts'"
          << (lobpcg ? " (LOBPCG: 10 iterations each)" :
                       " or 'Number of blocks'")
          << " in subsection 'Modal analysis'"
          << (lobpcg ? ", or set 'Eigen-solver = Krylov-Schur'." :
                       ", or move 'Shift' closer to the wanted frequencies.");
        throw ComputationError(o.str());
      }
    res.eigen_time = timer.wall_time();

    std::vector<Vec> vectors;
    for (int j = 0; j < solution.numVecs; ++j)
      {
        vectors.emplace_back(system.dof_map.locally_owned, system.comm);
        copy_column(vectors.back(), *solution.Evecs, j);
      }
    finish_modes(*pencil, system, rigid, vectors, wanted, res);
    return res;
  }
} // namespace meshtie
