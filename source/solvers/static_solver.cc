#include <deal.II/base/timer.h>

#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_parallel_block_vector.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/solvers/cell_block_smoother.h>
#include <meshtie/solvers/energy_error_control.h>
#include <meshtie/solvers/polynomial_multigrid.h>
#include <meshtie/solvers/solver_parameters.h>
#include <meshtie/solvers/solver_plan.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/low_order_refined.h>
#include <meshtie/system/matrix_free_operator.h>
#include <meshtie/system/pressure_blocks.h>
#include <meshtie/system/rigid_modes.h>

#include <Epetra_CrsMatrix.h>
#include <Epetra_MultiVector.h>
#include <Epetra_Vector.h>
#include <Teuchos_ParameterList.hpp>

#include <chrono>
#include <functional>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>

#include "saddle_point_solver.h"

namespace meshtie
{
  namespace
  {
    /** A matrix for SolverCG: y = A x by a function (assembled or matrix-free).
     */
    struct OperatorReference
    {
      const std::function<void(TrilinosWrappers::MPI::Vector &,
                               const TrilinosWrappers::MPI::Vector &)> &apply;
      void
      vmult(TrilinosWrappers::MPI::Vector       &y,
            const TrilinosWrappers::MPI::Vector &x) const
      {
        apply(y, x);
      }
    };

    /**
     * || |K| |u| + |f| ||: the size of the terms whose sum is the residual.
     * Evaluating f - K u in double precision leaves an error of a few
     * epsilon times this, so no solver can bring the residual below it: the
     * floor of thin parts, stiffness contrasts and large differences of scale.
     */
    double
    residual_terms_norm(const TrilinosWrappers::SparseMatrix &matrix,
                        const TrilinosWrappers::MPI::Vector  &u,
                        const TrilinosWrappers::MPI::Vector  &f)
    {
      Epetra_CrsMatrix abs_k(matrix.trilinos_matrix());
      for (int row = 0; row < abs_k.NumMyRows(); ++row)
        {
          int     n;
          double *values;
          abs_k.ExtractMyRowView(row, n, values);
          for (int k = 0; k < n; ++k)
            values[k] = std::abs(values[k]);
        }
      Epetra_Vector abs_u(u.trilinos_vector().Map()),
        terms(f.trilinos_vector().Map());
      abs_u.Abs(u.trilinos_vector());
      abs_k.Multiply(false, abs_u, terms);
      double norm = 0;
      for (int i = 0; i < terms.MyLength(); ++i)
        norm += std::pow(terms[i] + std::abs(f.trilinos_vector()[0][i]), 2);
      return std::sqrt(Utilities::MPI::sum(norm, u.get_mpi_communicator()));
    }
  } // namespace

  namespace
  {
    /**
     * One static solve (see solve_static()): the operator, the preconditioner
     * and the true residual of the condensed system, the corrections that
     * bring it below the tolerance or to its round-off floor, and the verdict
     * when neither is reached.
     */
    class StaticSolve
    {
    public:
      StaticSolve(const ElasticSystem           &system,
                  const SolverParameters        &prm,
                  const SolverPlan              &plan,
                  TrilinosWrappers::MPI::Vector &solution)
        : system(system)
        , prm(prm)
        , plan(plan)
        , solution(solution)
        , matrix_free(system.matrix_free.get())
        , pressure(system.pressure.get())
        , f(&system.rhs)
        , rhs_norm(f->l2_norm())
        , timer(system.comm, true)
        , entries_matrix(&system.matrix)
        , r(system.rhs)
        , correction(system.rhs)
        , correction_z(system.rhs)
      {}

      /** A direct solve with up to 6 corrections; the factorization kept in
       * @p keep if given. */
      void
      solve_direct(std::shared_ptr<DirectFactorization> *keep)
      {
        AssertThrow(!matrix_free && !pressure,
                    ExcMessage("a direct solve needs the assembled matrix"));
        stats.method = "direct (Amesos_Mumps)";
        timer.restart();
        const auto solver =
          std::make_shared<DirectFactorization>(system.matrix);
        stats.setup_time = timer.wall_time();
        Timer solve_timer(system.comm, true);
        solution = 0;
        solver->solve(solution, system.rhs);
        stats.relative_residual = true_residual();
        while (!good_enough(0.1) && stats.refinement_steps < max_corrections)
          {
            correction = 0;
            solver->solve(correction, r);
            solution += correction;
            const double previous   = stats.relative_residual;
            stats.relative_residual = true_residual();
            ++stats.refinement_steps;
            if (!(stats.relative_residual < 0.5 * previous))
              break; // refinement stagnates: the factorization is too
                     // inaccurate
          }
        // the error left, in the energy norm: |K^-1 r|_K^2 = r . K^-1 r, one
        // more back-substitution (relative to |u|_K^2 = u . (f - r))
        correction = 0;
        solver->solve(correction, r);
        stats.algebraic_error =
          std::sqrt(std::abs(correction * r) /
                    std::max(std::abs(solution * system.rhs - solution * r),
                             std::numeric_limits<double>::min()));
        stats.solve_time = solve_timer.wall_time();
        if (keep)
          *keep = solver;
      }

      /** An iterative solve (CG with AMG or p-multigrid, or GMRES for the
       * mixed formulation) from @p solution if @p warm. */
      void
      solve_iterative(const bool warm, const CoarseLevel *coarse)
      {
        stats.iterative = true;
        set_up_preconditioner(coarse);
        Timer solve_timer(system.comm, true);
        if (pressure)
          solve_saddle_point(system,
                             prm,
                             amg,
                             *f,
                             solution,
                             r,
                             stats,
                             [this](const double factor) {
                               return good_enough(factor);
                             });
        else
          {
            bool met_target = false;
            if (warm)
              stats.relative_residual =
                true_residual(); // (its constrained rows hold already)
            else
              {
                met_target              = run_cg(solution, *f, 0.);
                stats.relative_residual = true_residual();
              }
            // CG's own residual is updated by recursion and can sit below the
            // tolerance while the true one does not: restart from the solution
            // (with an energy target: until CG says it met it)
            while (!met_target && !good_enough(0.1) &&
                   stats.refinement_steps < max_corrections)
              {
                correction = 0;
                met_target = run_cg(correction, r, solution_energy());
                solution += correction;
                const double previous   = stats.relative_residual;
                stats.relative_residual = true_residual();
                ++stats.refinement_steps;
                if (!met_target && !(stats.relative_residual < 0.5 * previous))
                  break;
              }
            stats.met_energy_target = met_target;
            // stopped on the residual in fewer iterations than CG's estimate
            // needs: the residual in the preconditioner's norm, sqrt(r . P^-1
            // r)
            if (!met_target && stats.algebraic_error >= 1.)
              {
                precondition(correction, r);
                stats.algebraic_error =
                  std::sqrt(std::abs(correction * r) /
                            std::max(solution_energy(), 1e-300));
              }
          }
        stats.solve_time = solve_timer.wall_time();
      }

      /** The residual's verdict: a ComputationError where it is neither below
       * the tolerance nor at its round-off floor. */
      void
      check_accuracy()
      {
        stats.rhs_norm = rhs_norm;
        stats.at_roundoff_floor =
          stats.relative_residual > prm.tolerance && !stats.met_energy_target;
        if (!stats.met_energy_target && !good_enough(1.))
          {
            // the normwise backward error says whether the matrix is to blame
            // (round-off of a badly conditioned K) rather than the solver
            const double k_norm = entries_matrix ?
                                    entries_matrix->linfty_norm() :
                                    multigrid->diagonal().linfty_norm();
            const double backward =
              r.linfty_norm() /
              (k_norm * solution.linfty_norm() + f->linfty_norm());
            std::ostringstream o;
            o << "the static solve (" << stats.method
              << ") reached a relative residual of " << std::setprecision(2)
              << stats.relative_residual
              << ", not the asked 'Tolerance' = " << prm.tolerance
              << " of subsection Solver, after " << stats.refinement_steps
              << " corrections u += K^-1 r (normwise backward error "
              << backward << "; round-off of f - K u would explain "
              << stats.roundoff_floor << "). ";
            if (backward < 1e-12)
              o << "The solve is as accurate as double precision allows for this stiffness "
                   "matrix, which is badly conditioned (very thin parts, large stiffness "
                   "contrasts, or large differences of scale); loosen 'Tolerance' to "
                << std::setprecision(1) << 2 * stats.relative_residual
                << " or above if that accuracy is enough.";
            else
              o << "The stiffness matrix is singular or nearly so: check that every body is "
                   "supported and that the materials are sensible.";
            throw ComputationError(o.str());
          }
      }

      SolveStatistics stats;

    private:
      const ElasticSystem             &system;
      const SolverParameters          &prm;
      const SolverPlan                &plan;
      TrilinosWrappers::MPI::Vector   &solution;
      MatrixFreeElasticOperator *const matrix_free;
      // the mixed formulation's saddle point: solve_saddle_point()
      const PressureBlocks *const pressure;
      // the matrix-free system's right-hand side gets the diagonal of its
      // constrained rows once the low-order refined matrix is known
      TrilinosWrappers::MPI::Vector        matrix_free_rhs;
      const TrilinosWrappers::MPI::Vector *f;
      double                               rhs_norm;
      Timer                                timer;
      // the matrix for |K| in the round-off floor: K, or its LOR counterpart
      // (spectrally equivalent, entries of the same size) when there is no K
      TrilinosWrappers::SparseMatrix        lor_matrix;
      const TrilinosWrappers::SparseMatrix *entries_matrix;
      TrilinosWrappers::PreconditionAMG     amg;
      std::unique_ptr<PolynomialMultigrid>  multigrid;
      // the true residual r = f - K u and two work vectors
      TrilinosWrappers::MPI::Vector r, correction, correction_z;
      /** At most this many corrections u += K^-1 r (iterative refinement). */
      static constexpr unsigned int max_corrections = 6;

      /** y = K x: the assembled matrix or the matrix-free operator. */
      void
      apply(TrilinosWrappers::MPI::Vector       &y,
            const TrilinosWrappers::MPI::Vector &x) const
      {
        if (matrix_free)
          matrix_free->vmult(y, x);
        else
          system.matrix.vmult(y, x);
      }

      /** || |K||u| + |f| ||, or without any matrix its lower bound
       * || D|u| + |f| ||. */
      double
      terms_norm() const
      {
        if (entries_matrix)
          return residual_terms_norm(*entries_matrix, solution, *f);
        double norm = 0;
        for (unsigned int i = 0; i < solution.locally_owned_size(); ++i)
          norm += std::pow(multigrid->diagonal().trilinos_vector()[0][i] *
                               std::abs(solution.trilinos_vector()[0][i]) +
                             std::abs(f->trilinos_vector()[0][i]),
                           2);
        return std::sqrt(Utilities::MPI::sum(norm, system.comm));
      }

      /** The true residual r = f - K u of the condensed system, relative; the
       * recursive residual of CG and the accuracy of a factorization both
       * drift from it when K is badly conditioned (thin parts, stiffness
       * contrasts). */
      double
      true_residual()
      {
        timer.restart();
        apply(r, solution);
        stats.spmv_time = timer.wall_time();
        r.sadd(-1., 1., *f);
        return r.l2_norm() / rhs_norm;
      }

      /** The residual is below the tolerance, or at the round-off floor of
       * f - K u (refine down to ~5 epsilon of the terms, accept ~50 epsilon).
       * The floor copies the matrix: computed once, when first needed, for
       * the first solution (|K||u| hardly changes with the corrections). */
      bool
      good_enough(const double floor_factor)
      {
        if (stats.relative_residual <= prm.tolerance)
          return true;
        if (stats.roundoff_floor == 0)
          stats.roundoff_floor = 1e-14 * terms_norm() / rhs_norm;
        return stats.relative_residual <= floor_factor * stats.roundoff_floor;
      }

      /** p-multigrid (matrix-free, unless the low-order refined matrix is
       * asked for), or ML on the low-order refined matrix or on K; the
       * matrix-free right-hand side's constrained rows. */
      void
      set_up_preconditioner(const CoarseLevel *coarse)
      {
        // matrix-free: p-multigrid unless the low-order refined matrix is asked
        // for
        AssertThrow(!coarse || matrix_free,
                    ExcMessage(
                      "a given coarse level needs the matrix-free operator"));
        AssertThrow((matrix_free != nullptr) ==
                      (plan.op == SolverPlan::Operator::matrix_free),
                    ExcMessage("the operator is not the one of the plan"));
        const bool pmg = coarse || plan.preconditioner ==
                                     SolverPlan::Preconditioner::p_multigrid;
        const bool lor =
          !pmg && plan.preconditioner ==
                    SolverPlan::Preconditioner::amg_low_order_refined;
        timer.restart();
        if (pmg)
          multigrid = std::make_unique<PolynomialMultigrid>(
            system, *matrix_free, prm, plan, coarse);
        stats.method =
          std::string(matrix_free ? "matrix-free CG (" :
                      pressure    ? "AMG-GMRES (mixed u-p: " :
                                    "AMG-CG (") +
          (coarse ? "two levels: " + multigrid->smoother_description() + ", " +
                      coarse->description :
           pmg ? "p-multigrid: " + multigrid->smoother_description() +
                   ", ML on the trilinear level" :
                 std::string("ML") +
                   (lor ? " on the low-order refined matrix" : "")) +
          (pressure ?
             " of the shear part, block triangular with the pressure mass" :
             "") +
          (coarse                    ? ")" :
           prm.rigid_body_null_space ? ", 6 rigid-body modes)" :
                                       ", 3 translations)");
        if (pmg)
          {
            entries_matrix        = nullptr;
            stats.coarse_dofs     = multigrid->n_coarse_dofs();
            stats.smoother_degree = multigrid->smoother_degree();
            stats.max_eigenvalue  = multigrid->max_eigenvalue();
          }
        else if (lor)
          {
            assemble_low_order_refined(system, lor_matrix);
            stats.low_order_refined_time = timer.wall_time();
            stats.aggregation_threshold =
              setup_amg(system, lor_matrix, prm, amg, true);
          }
        else
          stats.aggregation_threshold =
            setup_amg(system, system.matrix, prm, amg);
        if (matrix_free)
          {
            // constrained rows: the LOR matrix's diagonal (or K's for
            // p-multigrid), so that they are the same decoupled equations for
            // the operator and its preconditioner
            if (lor)
              {
                entries_matrix = &lor_matrix;
                matrix_free->set_constrained_diagonal(lor_matrix);
              }
            matrix_free_rhs = system.rhs;
            matrix_free->set_constrained_rows(matrix_free_rhs);
            f        = &matrix_free_rhs;
            rhs_norm = f->l2_norm();
          }
        stats.setup_time = timer.wall_time();
      }

      void
      precondition(TrilinosWrappers::MPI::Vector       &z,
                   const TrilinosWrappers::MPI::Vector &b) const
      {
        if (multigrid)
          multigrid->vmult(z, b);
        else
          amg.vmult(z, b);
      }

      /** |u|_K^2 of the current solution, u . (f - r) (r: its true residual).
       */
      double
      solution_energy() const
      {
        return std::max(0., solution * *f - solution * r);
      }

      /** One CG run from x = 0 on K x = b; true if it stopped on the energy
       * target (prm.energy_target), false on the residual; estimates its
       * relative algebraic error in energy (base_energy: |u|_K^2 of the
       * solution that x corrects). */
      bool
      run_cg(TrilinosWrappers::MPI::Vector       &x,
             const TrilinosWrappers::MPI::Vector &b,
             const double                         base_energy)
      {
        const std::function<void(TrilinosWrappers::MPI::Vector &,
                                 const TrilinosWrappers::MPI::Vector &)>
          apply_k =
            [this](TrilinosWrappers::MPI::Vector       &y,
                   const TrilinosWrappers::MPI::Vector &v) { apply(y, v); };
        const OperatorReference k_operator{apply_k};
        const unsigned int      left = prm.max_iterations > stats.iterations ?
                                         prm.max_iterations - stats.iterations :
                                         0;
        correction_z.reinit(b, true);
        precondition(correction_z, b);
        EnergyErrorControl                      control(std::max(left, 1u),
                                   prm.tolerance * rhs_norm,
                                   correction_z * b,
                                   base_energy,
                                   prm.energy_target);
        SolverCG<TrilinosWrappers::MPI::Vector> cg(control);
        cg.connect_coefficients_slot(
          [&](const double alpha, const double beta) {
            control.coefficients(alpha, beta);
          });
        // a line now and then: a batch user sees a long solve progress
        const auto start     = std::chrono::steady_clock::now();
        double     last_line = 0;
        const bool talk      = prm.progress_interval > 0 &&
                          Utilities::MPI::this_mpi_process(system.comm) == 0;
        if (talk)
          cg.connect([&](const unsigned int it,
                         const double       residual,
                         const TrilinosWrappers::MPI::Vector &) {
            const double t = std::chrono::duration<double>(
                               std::chrono::steady_clock::now() - start)
                               .count();
            if (t - last_line >= prm.progress_interval)
              {
                last_line = t;
                std::cout << "  CG: iteration " << stats.iterations + it
                          << ", relative residual " << std::setprecision(2)
                          << residual / rhs_norm << std::setprecision(6) << " ("
                          << std::fixed << std::setprecision(0) << t << " s)"
                          << std::defaultfloat << std::setprecision(6)
                          << std::endl;
              }
            return SolverControl::success;
          });
        try
          {
            if (multigrid)
              cg.solve(k_operator, x, b, *multigrid);
            else
              cg.solve(k_operator, x, b, amg);
          }
        catch (const SolverControl::NoConvergence &e)
          {
            std::ostringstream o;
            o << "the static solve did not converge: CG stopped at 'Maximum iterations' = "
              << prm.max_iterations << " with relative residual "
              << std::setprecision(2) << e.last_residual / rhs_norm
              << " (asked for " << prm.tolerance
              << "). Raise 'Maximum iterations' in subsection Solver, loosen "
                 "'Tolerance', or use 'Type = direct' for a small problem. A "
                 "stagnating residual often means a body is not fully "
                 "supported.";
            throw ComputationError(o.str());
          }
        stats.iterations += control.last_step();
        stats.algebraic_error = control.relative_error();
        return control.met_target;
      }
    };
  } // namespace

  SolveStatistics
  solve_static(const ElasticSystem                  &system,
               const SolverParameters               &prm,
               const SolverPlan                     &plan,
               TrilinosWrappers::MPI::Vector        &solution,
               TrilinosWrappers::MPI::Vector        *condensed,
               const CoarseLevel                    *coarse,
               std::shared_ptr<DirectFactorization> *keep)
  {
    // a warm start: the condensed solution of an earlier solve of this system
    const bool warm = condensed && condensed->size() == system.dof_map.n_dofs();
    if (warm)
      solution = *condensed;
    else
      solution.reinit(system.dof_map.locally_owned, system.comm);
    if (system.rhs.l2_norm() == 0)
      {
        SolveStatistics stats;
        stats.method = "none (zero load and zero prescribed displacements)";
        stats.algebraic_error = 0;
        solution              = 0;
        if (condensed)
          *condensed = solution;
        system.constraints.distribute(solution);
        system.add_translation(solution);
        return stats;
      }
    StaticSolve solve(system, prm, plan, solution);
    if (plan.static_method == SolverPlan::StaticMethod::direct)
      solve.solve_direct(keep);
    else
      solve.solve_iterative(warm, coarse);
    solve.check_accuracy();
    if (condensed)
      *condensed = solution;
    system.constraints.distribute(solution);
    system.add_translation(solution);
    return solve.stats;
  }
} // namespace meshtie
