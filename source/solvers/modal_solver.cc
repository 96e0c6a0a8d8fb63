#include <deal.II/base/mpi.h>
#include <deal.II/base/timer.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/lapack_full_matrix.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/solvers/modal_solver.h>
#include <meshtie/system/low_order_refined.h>
#include <meshtie/solvers/static_solver.h>

#include <deal.II/lac/solver_cg.h>
#include <meshtie/system/rigid_modes.h>

#include <Amesos.h>
#include <AnasaziBasicEigenproblem.hpp>
#include <AnasaziBlockKrylovSchurSolMgr.hpp>
#include <AnasaziEpetraAdapter.hpp>
#include <Epetra_LinearProblem.h>
#include <Epetra_MultiVector.h>
#include <Epetra_Operator.h>

#include <cmath>
#include <sstream>

namespace meshtie
{
  namespace
  {
    /**
     * Y = (K - sigma M)^-1 M X, with a factorization of K - sigma M (direct)
     * or by AMG-preconditioned CG.
     */
    class ShiftInvert : public Epetra_Operator
    {
    public:
      ShiftInvert(const TrilinosWrappers::SparseMatrix &shifted_,
                  const Epetra_CrsMatrix &              mass_,
                  const TrilinosWrappers::PreconditionAMG *amg_,
                  const IndexSet &                      owned_,
                  const MPI_Comm                        comm_,
                  const double                          inner_tolerance_)
        : mass(mass_)
        , shifted(shifted_)
        , problem(const_cast<Epetra_CrsMatrix *>(&shifted_.trilinos_matrix()), nullptr, nullptr)
        , amg(amg_)
        , owned(owned_)
        , comm(comm_)
        , inner_tolerance(inner_tolerance_)
      {
        if (amg != nullptr)
          return;
        Amesos factory;
        solver.reset(factory.Create("Amesos_Mumps", problem));
        AssertThrow(solver, ExcMessage("Amesos_Mumps is not available in this Trilinos."));
        AssertThrow(solver->SymbolicFactorization() == 0 && solver->NumericFactorization() == 0,
                    ExcMessage("the factorization of K - sigma M failed"));
      }

      int
      Apply(const Epetra_MultiVector &x, Epetra_MultiVector &y) const override
      {
        Epetra_MultiVector mx(x);
        mass.Apply(x, mx);
        ++applications;
        if (amg == nullptr)
          {
            auto &p = const_cast<Epetra_LinearProblem &>(problem);
            p.SetLHS(&y);
            p.SetRHS(&mx);
            return solver->Solve();
          }
        TrilinosWrappers::MPI::Vector b(owned, comm), u(owned, comm);
        for (int j = 0; j < x.NumVectors(); ++j)
          {
            for (int i = 0; i < mx.MyLength(); ++i)
              b.trilinos_vector()[0][i] = mx[j][i];
            const double norm = b.l2_norm();
            u                 = 0;
            if (norm > 0)
              {
                SolverControl control(5000, inner_tolerance * norm, false, false);
                SolverCG<TrilinosWrappers::MPI::Vector> cg(control);
                cg.solve(shifted, u, b, *amg);
                inner_iterations += control.last_step();
              }
            for (int i = 0; i < mx.MyLength(); ++i)
              y[j][i] = u.trilinos_vector()[0][i];
          }
        return 0;
      }

      int SetUseTranspose(bool) override { return -1; }
      int ApplyInverse(const Epetra_MultiVector &, Epetra_MultiVector &) const override { return -1; }
      double NormInf() const override { return 0; }
      const char *Label() const override { return "(K - sigma M)^-1 M"; }
      bool UseTranspose() const override { return false; }
      bool HasNormInf() const override { return false; }
      const Epetra_Comm &Comm() const override { return mass.Comm(); }
      const Epetra_Map &OperatorDomainMap() const override { return mass.OperatorDomainMap(); }
      const Epetra_Map &OperatorRangeMap() const override { return mass.OperatorRangeMap(); }

      mutable unsigned int       applications     = 0;
      mutable unsigned long long inner_iterations = 0;

    private:
      const Epetra_CrsMatrix &                 mass;
      const TrilinosWrappers::SparseMatrix &   shifted;
      Epetra_LinearProblem                     problem;
      std::unique_ptr<Amesos_BaseSolver>       solver;
      const TrilinosWrappers::PreconditionAMG *amg;
      const IndexSet &                         owned;
      const MPI_Comm                           comm;
      const double                             inner_tolerance;
    };

    /** -1e-3 (pi c / L)^2 with the slowest longitudinal wave speed c and the assembly size L. */
    double
    automatic_shift(const ElasticSystem &system)
    {
      double c2 = std::numeric_limits<double>::max();
      for (const auto &b : system.bodies)
        c2 = std::min(c2, b->material.youngs_modulus / b->material.density);
      const double length = 2 * assembly_extent(system).second;
      return -1e-3 * numbers::PI * numbers::PI * c2 / (length * length);
    }

    /**
     * Rayleigh quotient lambda of @p x and its residual ||K x - lambda M x||
     * relative to max(||K x||, scale ||M x||) (rigid modes have K x ~ 0).
     */
    std::pair<double, double>
    rayleigh_quotient(const TrilinosWrappers::SparseMatrix &k,
                      const TrilinosWrappers::SparseMatrix &m,
                      const TrilinosWrappers::MPI::Vector & x,
                      const double                          scale)
    {
      TrilinosWrappers::MPI::Vector kx(x), mx(x);
      k.vmult(kx, x);
      m.vmult(mx, x);
      const double lambda = (x * kx) / (x * mx);
      const double k_norm = kx.l2_norm();
      kx.add(-lambda, mx);
      return {lambda, kx.l2_norm() / std::max({k_norm, scale * mx.l2_norm(), 1e-300})};
    }

    /**
     * Small models: all modes of K_ff x = lambda M_ff x on the free DoFs by
     * LAPACK (dense, on rank 0), the @p wanted lowest returned as vectors on
     * all DoFs (constrained entries 0). Krylov methods cannot serve a model
     * whose free DoFs are not many more than the modes asked for (the basis
     * exhausts the space and the orthogonalization never ends).
     */
    std::vector<std::pair<double, TrilinosWrappers::MPI::Vector>>
    dense_modes(const ElasticSystem &                 system,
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
      const unsigned int n = free.size();
      std::map<types::global_dof_index, unsigned int> index_of;
      for (unsigned int k = 0; k < n; ++k)
        index_of[free[k]] = k;
      // entries (row, column, K, M) of the owned free rows
      std::vector<double> entries;
      for (const auto i : mine)
        {
          std::map<types::global_dof_index, std::pair<double, double>> row;
          for (auto it = system.matrix.begin(i); it != system.matrix.end(i); ++it)
            row[it->column()].first += it->value();
          for (auto it = mass.begin(i); it != mass.end(i); ++it)
            row[it->column()].second += it->value();
          for (const auto &e : row)
            {
              const auto c = index_of.find(e.first);
              if (c == index_of.end())
                continue;
              entries.insert(entries.end(),
                             {double(index_of[i]), double(c->second), e.second.first,
                              e.second.second});
            }
        }
      const auto all = Utilities::MPI::gather(comm, entries, 0);
      std::vector<double> values(wanted, 0.), shapes(static_cast<std::size_t>(wanted) * n, 0.);
      if (Utilities::MPI::this_mpi_process(comm) == 0)
        {
          LAPACKFullMatrix<double> k(n, n), m(n, n);
          for (const auto &list : all)
            for (std::size_t e = 0; e + 3 < list.size(); e += 4)
              {
                k(static_cast<unsigned int>(list[e]), static_cast<unsigned int>(list[e + 1])) +=
                  list[e + 2];
                m(static_cast<unsigned int>(list[e]), static_cast<unsigned int>(list[e + 1])) +=
                  list[e + 3];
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
                shapes[static_cast<std::size_t>(j) * n + r] = vectors[order[j].second][r];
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
  } // namespace

  ModalResults
  solve_modes(const ElasticSystem &                 system,
              const TrilinosWrappers::SparseMatrix &mass,
              const ModalParameters &               prm,
              const SolverParameters &              amg_prm)
  {
    using MV = Epetra_MultiVector;
    using OP = Epetra_Operator;
    ModalResults res;
    res.shift        = std::isnan(prm.shift) ? automatic_shift(system) : prm.shift;

    // what the model can give: one mode per free (unconstrained) DoF
    types::global_dof_index n_free = 0;
    for (const auto i : system.dof_map.locally_owned)
      if (!system.constraints.is_constrained(i))
        ++n_free;
    n_free = Utilities::MPI::sum(n_free, system.comm);
    MESHTIE_REQUIRE(n_free > 0,
                    "subsection 'Modal analysis': every DoF of the model is fixed or tied, so it "
                    "has no natural modes. Free some boundaries.");
    MESHTIE_REQUIRE(prm.n_modes <= n_free,
                    "subsection 'Modal analysis': 'Number of modes' is " +
                      std::to_string(prm.n_modes) + ", but the model has only " +
                      std::to_string(n_free) +
                      " free DoFs (one mode each). Ask for at most " + std::to_string(n_free) +
                      " modes, or refine the mesh.");
    // the Krylov basis below must be smaller than the free DoFs; small models
    // (automatic choice) or models too small for the basis go dense
    const unsigned int krylov_basis =
      prm.n_blocks > 0 ?
        prm.n_blocks * prm.block_size :
        prm.block_size *
          std::max(3u, (2 * (prm.n_modes + std::max(4u, prm.n_modes / 4)) + prm.block_size - 1) /
                           prm.block_size +
                         1);
    if ((prm.inner_solver == "auto" && n_free <= 1500) ||
        (prm.n_blocks == 0 && krylov_basis >= n_free))
      {
        // dense: exact for small models, where a Krylov basis would exhaust the space
        res.inner_solver = "none (dense LAPACK eigen-solver)";
        res.shift  = 0;
        res.dense  = true;
        res.n_free = n_free;
        Timer timer(system.comm, true);
        const auto modes = dense_modes(system, mass, prm.n_modes);
        res.eigen_time   = timer.wall_time();
        // residuals relative to the largest mode's scale (rigid modes have K x ~ 0)
        const double top = std::abs(modes.back().first);
        for (const auto &mode : modes)
          {
            TrilinosWrappers::MPI::Vector x = mode.second;
            const auto [lambda, residual]   = rayleigh_quotient(system.matrix, mass, x, top);
            res.residuals.push_back(residual);
            system.constraints.distribute(x);
            x /= std::max(x.linfty_norm(), 1e-300);
            res.eigenvalues.push_back(lambda);
            res.modes.push_back(x);
          }
        return res;
      }
    const bool direct = prm.inner_solver == "direct" ||
                        (prm.inner_solver == "auto" && system.dof_map.n_dofs() <= 300000);
    res.inner_solver =
      direct ? std::string("direct (one Amesos_Mumps factorization of K - sigma M reused by every "
                           "step") +
                 (prm.inner_solver == "auto" ? ", chosen for <= 3e5 DoFs)" : ")") :
               std::string("AMG-CG (ML with the rigid-body modes on K - sigma M, to 1e-3 of the "
                           "tolerance") +
                 (prm.inner_solver == "auto" ? ", chosen for > 3e5 DoFs: a factorization would need tens of GB)" : ")");
    Timer timer(system.comm, true);

    TrilinosWrappers::SparseMatrix shifted;
    shifted.reinit(system.matrix);
    shifted.copy_from(system.matrix);
    shifted.add(-res.shift, mass);
    const Epetra_CrsMatrix &k = system.matrix.trilinos_matrix();
    const Epetra_CrsMatrix &m = mass.trilinos_matrix();
    TrilinosWrappers::PreconditionAMG amg;
    TrilinosWrappers::SparseMatrix    lor;
    if (!direct && use_low_order_refined(system, amg_prm))
      {
        // AMG on the low-order refined K minus sigma times the row sums of
        // M (positive: the integrals of the shape functions times the
        // density), which a negative shift makes definite for free assemblies
        assemble_low_order_refined(system, lor);
        TrilinosWrappers::MPI::Vector ones(system.dof_map.locally_owned, system.comm),
          row_sums(system.dof_map.locally_owned, system.comm);
        ones = 1.;
        mass.vmult(row_sums, ones);
        for (const auto i : system.dof_map.locally_owned)
          lor.add(i, i, -res.shift * row_sums(i));
        lor.compress(VectorOperation::add);
        setup_amg(system, lor, amg_prm, amg, true);
        const std::string what = "on K - sigma M";
        const auto        at   = res.inner_solver.find(what);
        if (at != std::string::npos)
          res.inner_solver.replace(at,
                                   what.size(),
                                   "on the low-order refined K - sigma diag(M 1)");
      }
    else if (!direct)
      setup_amg(system, shifted, amg_prm, amg);
    auto op = Teuchos::rcp(new ShiftInvert(shifted, m, direct ? nullptr : &amg,
                                           system.dof_map.locally_owned, system.comm,
                                           1e-3 * prm.tolerance));
    res.factorization_time = timer.wall_time();
    timer.restart();

    // a few more modes than asked for: clustered (nearly repeated) eigenvalues
    // are otherwise easily missed by a single-vector Krylov basis
    const unsigned int wanted     = prm.n_modes;
    const unsigned int nev        = wanted + std::max(4u, wanted / 4);
    const unsigned int block_size = prm.block_size;
    const unsigned int n_blocks =
      prm.n_blocks > 0 ? prm.n_blocks : std::max(3u, (2 * nev + block_size - 1) / block_size + 1);
    MESHTIE_REQUIRE(n_blocks * block_size >= nev + block_size,
                    "subsection 'Modal analysis': 'Number of blocks' = " + std::to_string(n_blocks) +
                      " with 'Block size' = " + std::to_string(block_size) +
                      " gives a Krylov basis of " + std::to_string(n_blocks * block_size) +
                      " vectors, too few for the " + std::to_string(nev) +
                      " modes computed (the asked ones and a few more): it needs at least " +
                      std::to_string((nev + 2 * block_size - 1) / block_size) +
                      " blocks. Raise it or set 0 (automatic).");
    MESHTIE_REQUIRE(n_blocks * block_size < n_free,
                    "subsection 'Modal analysis': the Krylov basis ('Number of blocks' x 'Block "
                    "size' = " + std::to_string(n_blocks * block_size) +
                      ") must be smaller than the model's " + std::to_string(n_free) +
                      " free DoFs. Lower 'Number of blocks' or set it to 0 (automatic).");
    auto start = Teuchos::rcp(new MV(k.RowMap(), block_size));
    start->Random();
    const auto first = system.dof_map.locally_owned.n_elements() > 0 ?
                         system.dof_map.locally_owned.nth_index_in_set(0) :
                         0;
    for (int i = 0; i < start->MyLength(); ++i)
      if (system.constraints.is_constrained(first + i))
        for (unsigned int j = 0; j < block_size; ++j)
          (*start)[j][i] = 0.;

    auto problem = Teuchos::rcp(new Anasazi::BasicEigenproblem<double, MV, OP>(
      op, Teuchos::rcp(&m, false), start));
    problem->setHermitian(true);
    problem->setNEV(nev);
    AssertThrow(problem->setProblem(), ExcMessage("Anasazi rejected the eigenproblem"));
    Teuchos::ParameterList list;
    list.set("Which", "LM");
    list.set("Block Size", static_cast<int>(block_size));
    list.set("Num Blocks", static_cast<int>(n_blocks));
    list.set("Maximum Restarts", static_cast<int>(prm.max_restarts));
    list.set("Convergence Tolerance", prm.tolerance);
    list.set("Verbosity", static_cast<int>(Anasazi::Errors));
    Anasazi::BlockKrylovSchurSolMgr<double, MV, OP> manager(problem, list);
    const Anasazi::ReturnType ret = manager.solve();
    res.restarts              = manager.getNumIters();
    res.operator_applications = op->applications;
    res.inner_iterations      = op->inner_iterations;
    const auto &solution      = problem->getSolution();
    if (ret != Anasazi::Converged || solution.numVecs < static_cast<int>(nev))
      {
        std::ostringstream o;
        o << "the eigen-solver did not converge: " << solution.numVecs << " of " << nev
          << " modes after " << res.restarts << " restarts (tolerance " << prm.tolerance
          << "). Raise 'Maximum restarts' or 'Number of blocks' in subsection 'Modal "
             "analysis', or move 'Shift' closer to the wanted frequencies.";
        throw ComputationError(o.str());
      }
    res.eigen_time = timer.wall_time();

    // Rayleigh quotients, residuals, normalization, constraints
    std::vector<std::pair<double, unsigned int>> order;
    std::vector<TrilinosWrappers::MPI::Vector>   vectors;
    for (int j = 0; j < solution.numVecs; ++j)
      {
        TrilinosWrappers::MPI::Vector x(system.dof_map.locally_owned, system.comm);
        for (int i = 0; i < solution.Evecs->MyLength(); ++i)
          x.trilinos_vector()[0][i] = (*solution.Evecs)[j][i];
        const auto [lambda, residual] =
          rayleigh_quotient(system.matrix, mass, x, std::abs(res.shift));
        res.residuals.push_back(residual);
        order.emplace_back(lambda, j);
        vectors.push_back(x);
      }
    std::vector<double> residuals;
    std::sort(order.begin(), order.end());
    order.resize(std::min<std::size_t>(order.size(), wanted));
    for (const auto &o : order)
      {
        TrilinosWrappers::MPI::Vector x = vectors[o.second];
        system.constraints.distribute(x);
        const double scale = std::max(x.linfty_norm(), 1e-300);
        x /= scale;
        res.eigenvalues.push_back(o.first);
        res.modes.push_back(x);
        residuals.push_back(res.residuals[o.second]);
      }
    res.residuals = residuals;
    return res;
  }
} // namespace meshtie
