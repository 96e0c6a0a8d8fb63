#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>

#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/lapack_full_matrix.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/solvers/modal_solver.h>
#include <meshtie/solvers/solver_parameters.h>
#include <meshtie/solvers/solver_plan.h>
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
  namespace
  {
    using namespace modal;

    /** What the model can give: one mode per free (unconstrained) DoF, of
     * which it has @p n_free; the asked modes checked against them. */
    void
    check_free_dofs(const types::global_dof_index n_free,
                    const ModalParameters        &prm)
    {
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
    }

    /** The inner solver a Krylov-Schur or LOBPCG run uses, in words. */
    std::string
    inner_solver_description(const bool lobpcg,
                             const bool direct,
                             const bool matrix_free,
                             const bool automatic)
    {
      if (lobpcg)
        return std::string("none (LOBPCG preconditioned by ") +
               (matrix_free ?
                  "p-multigrid on the matrix-free K - sigma M; no matrix of "
                  "the system's size" :
                  "ML with the rigid-body modes on K - sigma M") +
               (matrix_free && automatic ?
                  ", chosen for > 3e5 DoFs: a factorization would need "
                  "tens of GB)" :
                  ")");
      if (direct)
        return std::string(
                 "direct (one Amesos_Mumps factorization of K - sigma M reused "
                 "by every step") +
               (automatic ? ", chosen for <= 3e5 DoFs)" : ")");
      if (matrix_free)
        return "matrix-free (CG with p-multigrid on the matrix-free K - sigma "
               "M, to 1e-3 of the tolerance; no matrix of the system's size)";
      return std::string(
               "AMG-CG (ML with the rigid-body modes on K - sigma M, to 1e-3 of "
               "the tolerance") +
             (automatic ?
                ", chosen for > 3e5 DoFs with a mixed u-p body: a "
                "factorization would need tens of GB, the matrix-free operator "
                "has no pressure)" :
                ")");
    }

    /** The sizes of the Krylov-Schur basis and the LOBPCG block. */
    struct KrylovSizes
    {
      /** Modes computed (the asked elastic ones and a few more). */
      unsigned int nev        = 0;
      unsigned int block_size = 0, n_blocks = 0, lobpcg_block = 0;
    };

    /** The sizes for @p n_rigid deflated modes, checked against the model's
     * @p n_free free DoFs. */
    KrylovSizes
    krylov_sizes(const ModalParameters        &prm,
                 const unsigned int            n_rigid,
                 const types::global_dof_index n_free)
    {
      // a few more modes than asked for: clustered (nearly repeated)
      // eigenvalues are otherwise easily missed by a single-vector Krylov
      // basis
      KrylovSizes        s;
      const unsigned int wanted  = prm.n_modes;
      const unsigned int elastic = wanted > n_rigid ? wanted - n_rigid : 1;
      s.nev                      = elastic + std::max(4u, elastic / 4);
      s.block_size               = prm.block_size;
      s.n_blocks =
        prm.n_blocks > 0 ?
          prm.n_blocks :
          std::max(3u, (2 * s.nev + s.block_size - 1) / s.block_size + 1);
      const unsigned int basis = s.n_blocks * s.block_size;
      MESHTIE_REQUIRE(
        basis >= s.nev + s.block_size,
        "subsection 'Modal analysis': 'Number of blocks' = " +
          std::to_string(s.n_blocks) +
          " with 'Block size' = " + std::to_string(s.block_size) +
          " gives a Krylov basis of " + std::to_string(basis) +
          " vectors, too few for the " + std::to_string(s.nev) +
          " modes computed (the asked ones and a few more" +
          (n_rigid == 0 ? std::string() :
                          ", less the " + std::to_string(n_rigid) +
                            " rigid-body modes known exactly") +
          "): it needs at least " +
          std::to_string((s.nev + 2 * s.block_size - 1) / s.block_size) +
          " blocks. Raise it or set 0 (automatic).");
      MESHTIE_REQUIRE(
        basis + n_rigid < n_free,
        "subsection 'Modal analysis': the Krylov basis ('Number of blocks' x 'Block "
        "size' = " +
          std::to_string(basis) + ") must be smaller than the model's " +
          std::to_string(n_free) +
          " free DoFs. Lower 'Number of blocks' or set it to 0 (automatic).");
      // LOBPCG: one block of all the computed modes and a third more (fewer
      // iterations; measured on the split cube: block 24 for 18 modes 24
      // iterations, block 18 38)
      s.lobpcg_block = s.nev + (s.nev + 2) / 3;
      return s;
    }

    /** Random start vectors, zero on the constrained DoFs. */
    Teuchos::RCP<MV>
    start_vectors(const ElasticSystem &system,
                  const Epetra_Map    &map,
                  const unsigned int   size)
    {
      auto start = Teuchos::rcp(new MV(map, size));
      start->Random();
      const auto first = system.dof_map.locally_owned.n_elements() > 0 ?
                           system.dof_map.locally_owned.nth_index_in_set(0) :
                           0;
      for (int i = 0; i < start->MyLength(); ++i)
        if (system.constraints.is_constrained(first + i))
          for (unsigned int j = 0; j < size; ++j)
            (*start)[j][i] = 0.;
      return start;
    }

    /** Anasazi's LOBPCG or block Krylov-Schur on @p problem: its return
     * code; the iterations in @p res. */
    Anasazi::ReturnType
    run_anasazi(
      const Teuchos::RCP<Anasazi::BasicEigenproblem<double, MV, OP>> &problem,
      const ModalParameters                                          &prm,
      const bool                                                      lobpcg,
      const KrylovSizes                                              &sizes,
      ModalResults                                                   &res)
    {
      Teuchos::ParameterList list;
      list.set("Convergence Tolerance", prm.tolerance);
      list.set("Verbosity", static_cast<int>(Anasazi::Errors));
      Anasazi::ReturnType ret;
      if (lobpcg)
        {
          list.set("Which", "SR");
          list.set("Block Size", static_cast<int>(sizes.lobpcg_block));
          list.set("Maximum Iterations",
                   static_cast<int>(10 * prm.max_restarts));
          list.set("Use Locking", true);
          list.set("Full Ortho", true);
          Anasazi::LOBPCGSolMgr<double, MV, OP> manager(problem, list);
          ret          = manager.solve();
          res.restarts = manager.getNumIters();
        }
      else
        {
          list.set("Which", "LM");
          list.set("Block Size", static_cast<int>(sizes.block_size));
          list.set("Num Blocks", static_cast<int>(sizes.n_blocks));
          list.set("Maximum Restarts", static_cast<int>(prm.max_restarts));
          // keep one more Ritz vector per converged one at a restart (as
          // ARPACK does): with the fixed nev a cut through a close pair
          // (2777.733 / 2777.834 Hz on the split cube) stalled for 700
          // iterations
          list.set("Dynamic Extra NEV", true);
          Anasazi::BlockKrylovSchurSolMgr<double, MV, OP> manager(problem,
                                                                  list);
          ret          = manager.solve();
          res.restarts = manager.getNumIters();
        }
      return ret;
    }
    /** Why the eigen-solve stopped short, and what to change. */
    std::string
    not_converged(const ModalResults    &res,
                  const ModalParameters &prm,
                  const bool             lobpcg,
                  const int              found,
                  const unsigned int     nev)
    {
      std::ostringstream o;
      o << "the eigen-solver (" << res.method << ") did not converge: " << found
        << " of " << nev << " modes after " << res.restarts
        << " iterations (tolerance " << prm.tolerance
        << "). Raise 'Maximum restarts'"
        << (lobpcg ? " (LOBPCG: 10 iterations each)" : " or 'Number of blocks'")
        << " in subsection 'Modal analysis'"
        << (lobpcg ? ", or set 'Eigen-solver = Krylov-Schur'." :
                     ", or move 'Shift' closer to the wanted frequencies.");
      return o.str();
    }
  } // namespace

  ModalResults
  solve_modes(const ElasticSystem                  &system,
              const TrilinosWrappers::SparseMatrix *mass,
              const ModalParameters                &prm,
              const SolverParameters               &amg_prm,
              const SolverPlan                     &plan,
              const std::vector<Vec>               &rigid_motions,
              const std::string                    &purpose)
  {
    check_free_dofs(plan.n_free, prm);
    const bool matrix_free = mass == nullptr;
    AssertThrow(matrix_free ==
                  (plan.modal_operator == SolverPlan::Operator::matrix_free),
                ExcMessage("the modal operator is not the one of the plan"));
    // the dense solve or the Krylov-Schur or LOBPCG one (the plan)
    plan.check_modal(prm);
    if (plan.eigen_solver == SolverPlan::EigenSolver::dense)
      return solve_dense(system, *mass, prm, amg_prm, plan.n_free);
    ModalResults res;
    res.shift = std::isnan(prm.shift) ? automatic_shift(system) : prm.shift;
    const bool automatic =
      prm.inner_solver == ModalParameters::InnerSolver::automatic;
    const bool direct = plan.modal_inner == SolverPlan::ModalInner::direct;
    const bool lobpcg = plan.eigen_solver == SolverPlan::EigenSolver::lobpcg;
    res.method        = lobpcg ? "LOBPCG" : "Krylov-Schur";
    res.inner_solver =
      inner_solver_description(lobpcg, direct, matrix_free, automatic);
    const double                  inner_tolerance = 1e-3 * prm.tolerance;
    Timer                         timer(system.comm, true);
    const std::unique_ptr<Pencil> pencil =
      make_pencil(system, mass, prm, amg_prm, plan, inner_tolerance, res);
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
    res.n_deflated           = rigid.size();
    const KrylovSizes  sizes = krylov_sizes(prm, rigid.size(), plan.n_free);
    const unsigned int nev   = sizes.nev;

    auto problem = Teuchos::rcp(new Anasazi::BasicEigenproblem<double, MV, OP>(
      lobpcg ? op_k : op_si,
      op_m,
      start_vectors(system,
                    map,
                    lobpcg ? sizes.lobpcg_block : sizes.block_size)));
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
    const Anasazi::ReturnType ret =
      run_anasazi(problem, prm, lobpcg, sizes, res);
    const auto &op            = lobpcg ? op_k : op_si;
    res.operator_applications = op->applications;
    res.inner_iterations      = pencil->inner_iterations;
    const auto &solution      = problem->getSolution();
    if (ret != Anasazi::Converged || solution.numVecs < static_cast<int>(nev))
      throw ComputationError(
        not_converged(res, prm, lobpcg, solution.numVecs, nev));
    res.eigen_time = timer.wall_time();

    std::vector<Vec> vectors;
    for (int j = 0; j < solution.numVecs; ++j)
      {
        vectors.emplace_back(system.dof_map.locally_owned, system.comm);
        copy_column(vectors.back(), *solution.Evecs, j);
      }
    finish_modes(*pencil, system, rigid, vectors, prm.n_modes, res);
    return res;
  }
} // namespace meshtie
