/**
 * The pencil (K, M) for the eigen-solvers of modal_solver.cc: the assembled
 * and matrix-free pencils with their inner solves of K - sigma M, and the
 * Epetra operators Anasazi applies (M, K, the shift-inverted operator, the
 * preconditioner; with a progress line for long solves). A private header
 * of modal_solver.cc, kept apart so that the eigen-solver driver reads on
 * its own.
 */
#ifndef meshtie_solvers_modal_pencil_h
#define meshtie_solvers_modal_pencil_h

#include <deal.II/base/mpi.h>

#include <deal.II/lac/lapack_full_matrix.h>
#include <deal.II/lac/solver_cg.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/solvers/modal_solver.h>
#include <meshtie/solvers/polynomial_multigrid.h>
#include <meshtie/solvers/solver_parameters.h>
#include <meshtie/solvers/solver_plan.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/elastic_system.h>
#include <meshtie/system/low_order_refined.h>
#include <meshtie/system/matrix_free_operator.h>

#include <Amesos.h>
#include <Epetra_LinearProblem.h>
#include <Epetra_MultiVector.h>
#include <Epetra_Operator.h>

#include <chrono>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <memory>
#include <string>

namespace meshtie
{
  namespace modal
  {
    using Vec = TrilinosWrappers::MPI::Vector;
    using MV  = Epetra_MultiVector;
    using OP  = Epetra_Operator;

    inline void
    copy_column(Vec &v, const MV &x, const int j)
    {
      if (x.MyLength() > 0)
        std::memcpy(v.trilinos_vector()[0],
                    x[j],
                    x.MyLength() * sizeof(double));
    }

    inline void
    copy_column(MV &y, const int j, const Vec &v)
    {
      if (y.MyLength() > 0)
        std::memcpy(y[j],
                    v.trilinos_vector()[0],
                    y.MyLength() * sizeof(double));
    }

    /**
     * The pencil (K, M) of the constrained system and the inner solves of
     * K - sigma M: assembled matrices (direct or AMG-CG) or matrix-free
     * operators (p-multigrid CG). Vectors have their constrained entries 0.
     */
    class Pencil
    {
    public:
      virtual ~Pencil() = default;
      virtual void
      stiffness(Vec &y, const Vec &x) const = 0;
      virtual void
      mass(Vec &y, const Vec &x) const = 0;
      /** The columns of @p y = (K - sigma M)^-1 the columns of @p b. */
      virtual void
      solve(const MV &b, MV &y) const = 0;
      /** The columns of @p y = M the columns of @p x. */
      virtual void
      mass(const MV &x, MV &y) const
      {
        by_columns([this](Vec &v, const Vec &u) { mass(v, u); }, x, y);
      }
      /** The columns of @p y = K the columns of @p x. */
      void
      stiffness(const MV &x, MV &y) const
      {
        by_columns([this](Vec &v, const Vec &u) { stiffness(v, u); }, x, y);
      }
      /** A preconditioner of K - sigma M (iterative pencils). */
      virtual void
      precondition(const MV &, MV &) const
      {
        AssertThrow(false, ExcMessage("this pencil has no preconditioner"));
      }
      /** max K_ii / M_ii over the free DoFs. */
      virtual double
      lambda_max() const = 0;

      mutable unsigned long long inner_iterations = 0;
      /**
       * CG iterations an inner solve may take (cg_solve); the subspace
       * iteration of the modal error estimate sets fewer (its solves to 1e-2
       * take 5-40 where the preconditioner suits the cells) and fails with
       * slow_solve_message beyond them.
       */
      unsigned int max_inner_iterations = 5000;
      std::string  slow_solve_message;

    protected:
      Pencil(const ElasticSystem &system)
        : in(system.dof_map.locally_owned, system.comm)
        , out(in)
      {}
      mutable Vec in, out;

      /** The columns of @p y = f(the columns of @p x), through Trilinos
       * vectors. */
      template <typename F>
      void
      by_columns(const F &f, const MV &x, MV &y) const
      {
        for (int j = 0; j < x.NumVectors(); ++j)
          {
            copy_column(in, x, j);
            f(out, in);
            copy_column(y, j, out);
          }
      }

      /** CG on @p a with @p preconditioner, column by column, to @p tolerance
       * relative. */
      template <typename Matrix, typename Preconditioner>
      void
      cg_solve(const Matrix         &a,
               const Preconditioner &preconditioner,
               const double          tolerance,
               const MV             &b,
               MV                   &y) const
      {
        for (int j = 0; j < b.NumVectors(); ++j)
          {
            copy_column(in, b, j);
            const double norm = in.l2_norm();
            out               = 0;
            if (norm > 0)
              {
                SolverControl control(max_inner_iterations,
                                      tolerance * norm,
                                      false,
                                      false);
                SolverCG<Vec> cg(control);
                try
                  {
                    cg.solve(a, out, in, preconditioner);
                  }
                catch (const SolverControl::NoConvergence &e)
                  {
                    if (!slow_solve_message.empty())
                      throw ComputationError(
                        slow_solve_message + " (CG stopped after " +
                        std::to_string(e.last_step) +
                        " iterations at a relative residual of " +
                        num(e.last_residual / norm, 2) + ")");
                    throw ComputationError(
                      "an inner solve of (K - sigma M) y = M x did not converge (CG, " +
                      std::to_string(e.last_step) +
                      " iterations, relative residual " +
                      std::to_string(e.last_residual / norm) +
                      "). K - sigma M must be positive definite for CG: with a positive "
                      "'Shift' in subsection 'Modal analysis', keep it below the lowest "
                      "eigenvalue, or use 'automatic' (below zero) or 'Inner solver = direct'.");
                  }
                inner_iterations += control.last_step();
              }
            copy_column(y, j, out);
          }
      }
    };

    class AssembledPencil : public Pencil
    {
    public:
      enum class Inner
      {
        none,
        direct,
        amg_cg
      };

      AssembledPencil(const ElasticSystem                  &system_,
                      const TrilinosWrappers::SparseMatrix &mass_,
                      const double                          shift,
                      const Inner                           inner,
                      const bool                            low_order_refined,
                      const SolverParameters               &amg_prm,
                      const double                          tolerance_,
                      std::string                          &description)
        : Pencil(system_)
        , system(system_)
        , mass_matrix(mass_)
        , tolerance(tolerance_)
      {
        if (inner == Inner::none)
          return;
        shifted.reinit(system.matrix);
        shifted.copy_from(system.matrix);
        shifted.add(-shift, mass_matrix);
        if (inner == Inner::direct)
          {
            problem = std::make_unique<Epetra_LinearProblem>(
              const_cast<Epetra_CrsMatrix *>(&shifted.trilinos_matrix()),
              nullptr,
              nullptr);
            Amesos factory;
            solver.reset(factory.Create("Amesos_Mumps", *problem));
            AssertThrow(solver,
                        ExcMessage(
                          "Amesos_Mumps is not available in this Trilinos."));
            AssertThrow(solver->SymbolicFactorization() == 0 &&
                          solver->NumericFactorization() == 0,
                        ExcMessage("the factorization of K - sigma M failed"));
          }
        else if (low_order_refined)
          {
            // AMG on the low-order refined K minus sigma times the row sums of
            // M (positive: the integrals of the shape functions times the
            // density), which a negative shift makes definite for free
            // assemblies
            assemble_low_order_refined(system, lor);
            Vec ones(system.dof_map.locally_owned, system.comm), row_sums(ones);
            ones = 1.;
            mass_matrix.vmult(row_sums, ones);
            for (const auto i : system.dof_map.locally_owned)
              lor.add(i, i, -shift * row_sums(i));
            lor.compress(VectorOperation::add);
            setup_amg(system, lor, amg_prm, amg, true);
            const std::string what = "on K - sigma M";
            const auto        at   = description.find(what);
            if (at != std::string::npos)
              description.replace(
                at,
                what.size(),
                "on the low-order refined K - sigma diag(M 1)");
          }
        else
          setup_amg(system, shifted, amg_prm, amg);
      }

      void
      stiffness(Vec &y, const Vec &x) const override
      {
        system.matrix.vmult(y, x);
      }
      using Pencil::mass;
      void
      mass(Vec &y, const Vec &x) const override
      {
        mass_matrix.vmult(y, x);
      }
      void
      mass(const MV &x, MV &y) const override
      {
        mass_matrix.trilinos_matrix().Apply(x, y);
      }
      void
      solve(const MV &b, MV &y) const override
      {
        if (solver)
          {
            problem->SetLHS(&y);
            problem->SetRHS(const_cast<MV *>(&b));
            AssertThrow(solver->Solve() == 0,
                        ExcMessage("the MUMPS solve failed"));
          }
        else
          cg_solve(shifted, amg, tolerance, b, y);
      }
      void
      precondition(const MV &r, MV &z) const override
      {
        by_columns([this](Vec &v, const Vec &u) { amg.vmult(v, u); }, r, z);
      }
      double
      lambda_max() const override
      {
        double l = 0;
        for (const auto i : system.dof_map.locally_owned)
          if (!system.constraints.is_constrained(i) &&
              mass_matrix.diag_element(i) > 0)
            l = std::max(l,
                         system.matrix.diag_element(i) /
                           mass_matrix.diag_element(i));
        return Utilities::MPI::max(l, system.comm);
      }

    private:
      const ElasticSystem                  &system;
      const TrilinosWrappers::SparseMatrix &mass_matrix;
      const double                          tolerance;
      TrilinosWrappers::SparseMatrix        shifted, lor;
      std::unique_ptr<Epetra_LinearProblem> problem;
      std::unique_ptr<Amesos_BaseSolver>    solver;
      TrilinosWrappers::PreconditionAMG     amg;
    };

    /**
     * K - sigma M as the matrix-free operator with a mass term (no matrix
     * of the system's size), CG preconditioned by p-multigrid on it (the
     * coarse level: the Galerkin product of K - sigma M on the trilinear
     * field, with ML).
     */
    class MatrixFreePencil : public Pencil
    {
    public:
      MatrixFreePencil(const ElasticSystem    &system_,
                       const bool              lumped,
                       const double            shift_,
                       const SolverParameters &prm,
                       const SolverPlan       &plan,
                       const double            tolerance_)
        : Pencil(system_)
        , system(system_)
        , op(*system_.matrix_free)
        , shift(shift_)
        , tolerance(tolerance_)
        , work(in)
      {
        op.set_mass(lumped, -shift);
        multigrid =
          std::make_unique<PolynomialMultigrid>(system, op, prm, plan);
      }

      void
      stiffness(Vec &y, const Vec &x) const override
      {
        // (K - sigma M) x + sigma M x (constrained entries of x are 0)
        op.vmult(y, x);
        op.vmult_mass(work, x);
        y.add(shift, work);
      }
      using Pencil::mass;
      void
      mass(Vec &y, const Vec &x) const override
      {
        op.vmult_mass(y, x);
      }
      void
      solve(const MV &b, MV &y) const override
      {
        cg_solve(op, *multigrid, tolerance, b, y);
      }
      void
      precondition(const MV &r, MV &z) const override
      {
        by_columns([this](Vec &v, const Vec &u) { multigrid->vmult(v, u); },
                   r,
                   z);
      }
      double
      lambda_max() const override
      {
        // the diagonal of the condensed K - sigma M over M's
        double l = 0;
        for (const auto i : system.dof_map.locally_owned)
          if (!system.constraints.is_constrained(i) &&
              op.mass_diagonal()(i) > 0)
            l = std::max(l,
                         (multigrid->diagonal()(i) +
                          shift * op.mass_diagonal()(i)) /
                           op.mass_diagonal()(i));
        return Utilities::MPI::max(l, system.comm);
      }
      types::global_dof_index
      coarse_dofs() const
      {
        return multigrid->n_coarse_dofs();
      }
      std::string
      smoother_description() const
      {
        return multigrid->smoother_description();
      }

    private:
      const ElasticSystem                 &system;
      MatrixFreeElasticOperator           &op;
      const double                         shift;
      const double                         tolerance;
      std::unique_ptr<PolynomialMultigrid> multigrid;
      mutable Vec                          work;
    };

    /**
     * An Epetra operator for Anasazi: M, K, the shift-inverted
     * (K - sigma M)^-1 M, or the preconditioner of K - sigma M.
     */
    class PencilOperator : public Epetra_Operator
    {
    public:
      enum class What
      {
        mass,
        stiffness,
        shift_invert,
        preconditioner
      };
      PencilOperator(const Pencil     &pencil_,
                     const Epetra_Map &map_,
                     const What        what_)
        : pencil(pencil_)
        , map(map_)
        , what(what_)
      {}

      /**
       * A line on rank 0 every @p interval seconds (0: none) while the
       * eigen-solver applies this operator: @p label, the applications so
       * far of @p what, the elapsed time (a batch user sees a long
       * eigen-solve progress).
       */
      void
      report_progress(const double       interval,
                      const std::string &label,
                      const std::string &what)
      {
        progress_interval = interval;
        progress_label    = label;
        progress_what     = what;
        progress_start    = std::chrono::steady_clock::now();
      }

      int
      Apply(const MV &x, MV &y) const override
      {
        ++applications;
        if (progress_interval > 0 && x.Comm().MyPID() == 0)
          {
            const double t =
              std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                            progress_start)
                .count();
            if (t - progress_last >= progress_interval)
              {
                progress_last = t;
                std::cout << "  eigen-solve " << progress_label << " "
                          << applications << " " << progress_what
                          << " (blocks of vectors), " << std::fixed
                          << std::setprecision(0) << t << " s"
                          << std::defaultfloat << std::setprecision(6)
                          << std::endl;
              }
          }
        switch (what)
          {
            case What::mass:
              pencil.mass(x, y);
              break;
            case What::stiffness:
              pencil.stiffness(x, y);
              break;
            case What::preconditioner:
              pencil.precondition(x, y);
              break;
            case What::shift_invert:
              {
                MV mx(x);
                pencil.mass(x, mx);
                pencil.solve(mx, y);
                break;
              }
          }
        return 0;
      }

      int
      SetUseTranspose(bool) override
      {
        return -1;
      }
      int
      ApplyInverse(const MV &, MV &) const override
      {
        return -1;
      }
      double
      NormInf() const override
      {
        return 0;
      }
      const char *
      Label() const override
      {
        return "pencil operator";
      }
      bool
      UseTranspose() const override
      {
        return false;
      }
      bool
      HasNormInf() const override
      {
        return false;
      }
      const Epetra_Comm &
      Comm() const override
      {
        return map.Comm();
      }
      const Epetra_Map &
      OperatorDomainMap() const override
      {
        return map;
      }
      const Epetra_Map &
      OperatorRangeMap() const override
      {
        return map;
      }

      mutable unsigned int applications = 0;

    private:
      double                                progress_interval = 0;
      std::string                           progress_label, progress_what;
      std::chrono::steady_clock::time_point progress_start;
      mutable double                        progress_last = 0;
      const Pencil                         &pencil;
      const Epetra_Map                     &map;
      const What                            what;
    };

    /**
     * Rayleigh quotient lambda of @p x and its residual ||K x - lambda M x||
     * relative to max(||K x||, scale ||M x||) (modal_ritz.cc).
     */
    std::pair<double, double>
    rayleigh_quotient(const Pencil &pencil, const Vec &x, double scale);

    /**
     * The modes of a finished eigen-solve into @p res: Rayleigh quotients
     * and residuals of the deflated rigid modes @p rigid (relative to
     * lambda_max) and of @p vectors (relative to |shift|), in order of the
     * eigenvalue, constraints distributed, normalised to max 1; the first
     * @p wanted are the modes, the others extra_modes (modal_ritz.cc).
     */
    void
    finish_modes(const Pencil                              &pencil,
                 const ElasticSystem                       &system,
                 const std::vector<std::pair<double, Vec>> &rigid,
                 const std::vector<Vec>                    &vectors,
                 unsigned int                               wanted,
                 ModalResults                              &res);

    /** The rigid motions that are exact modes of the pencil (modal_ritz.cc).
     */
    std::vector<std::pair<double, Vec>>
    exact_rigid_modes(const Pencil           &pencil,
                      const std::vector<Vec> &motions,
                      double                  lambda_max);

    /**
     * Rayleigh-Ritz on a small pencil (the Gram matrices @p mr, @p kr of a few
     * vectors): the Ritz values and each one's coefficients on the vectors,
     * combinations whose M-norm is below @p drop of the largest dropped
     * (modal_ritz.cc).
     */
    std::vector<std::pair<double, std::vector<double>>>
    small_ritz(const LAPACKFullMatrix<double> &mr,
               const LAPACKFullMatrix<double> &kr,
               double                          drop);

    /**
     * The pencil of an eigen-solve: matrix-free without @p mass, else
     * assembled, its inner solve direct or AMG-CG, to @p inner_tolerance; the
     * inner solver's description (res.inner_solver, set by the caller) gets
     * the p-multigrid's smoother after "p-multigrid" (modal_ritz.cc).
     */
    std::unique_ptr<Pencil>
    make_pencil(const ElasticSystem                  &system,
                const TrilinosWrappers::SparseMatrix *mass,
                const ModalParameters                &prm,
                const SolverParameters               &amg_prm,
                const SolverPlan                     &plan,
                double                                inner_tolerance,
                ModalResults                         &res);

    /** The shift of 'Shift = automatic' (modal_ritz.cc). */
    double
    automatic_shift(const ElasticSystem &system);

    /**
     * A model of @p n_free free DoFs: every mode from the dense LAPACK solve
     * of the assembled matrices, the asked ones and a few more (the guards of
     * a subspace iteration from these modes); entries a dense solve has no
     * use for listed in unused_entries (dense_modes.cc).
     */
    ModalResults
    solve_dense(const ElasticSystem                  &system,
                const TrilinosWrappers::SparseMatrix &mass,
                const ModalParameters                &prm,
                const SolverParameters               &amg_prm,
                types::global_dof_index               n_free);
  } // namespace modal
} // namespace meshtie

#endif
