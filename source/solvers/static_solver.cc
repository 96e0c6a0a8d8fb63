#include <deal.II/base/timer.h>
#include <deal.II/lac/solver_cg.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/lac/trilinos_precondition.h>
#include <deal.II/lac/trilinos_solver.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/rigid_modes.h>

#include <Epetra_MultiVector.h>
#include <Teuchos_ParameterList.hpp>

#include <iomanip>
#include <sstream>

namespace meshtie
{
  double
  setup_amg(const ElasticSystem &                 system,
            const TrilinosWrappers::SparseMatrix &matrix,
            const SolverParameters &              prm,
            TrilinosWrappers::PreconditionAMG &   amg)
  {
    unsigned int max_degree = 1;
    for (const auto &b : system.bodies)
      max_degree = std::max(max_degree, b->parameters.fe_degree);
    const double threshold = prm.aggregation_threshold >= 0 ? prm.aggregation_threshold :
                                                              (max_degree == 1 ? 1e-4 : 0.02);
    TrilinosWrappers::PreconditionAMG::AdditionalData data;
    data.elliptic              = true;
    data.higher_order_elements = max_degree > 1;
    data.n_cycles              = 1;
    data.w_cycle               = false;
    data.aggregation_threshold = threshold;
    data.smoother_sweeps       = prm.smoother_sweeps;
    data.smoother_type         = "Chebyshev";
    data.coarse_type           = "Amesos-KLU";
    data.output_details        = false;

    Teuchos::ParameterList              list;
    std::unique_ptr<Epetra_MultiVector> constant_modes;
    data.set_parameters(list, constant_modes, matrix);
    const Epetra_Map & map = matrix.trilinos_matrix().RowMap();
    Epetra_MultiVector modes(map, 6, true);
    fill_rigid_body_modes(system, modes);
    list.set("PDE equations", 3);
    list.set("null space: type", "pre-computed");
    list.set("null space: dimension", prm.rigid_body_null_space ? 6 : 3);
    list.set("null space: vectors", modes.Values());
    list.set("null space: add default vectors", false);
    amg.initialize(matrix, list);
    return threshold;
  }

  SolveStatistics
  solve_static(const ElasticSystem &          system,
               const SolverParameters &       prm,
               TrilinosWrappers::MPI::Vector &solution)
  {
    SolveStatistics stats;
    solution.reinit(system.dof_map.locally_owned, system.comm);
    const double rhs_norm = system.rhs.l2_norm();
    Timer        timer(system.comm, true);

    if (rhs_norm == 0)
      {
        stats.method = "none (zero load and zero prescribed displacements)";
        system.constraints.distribute(solution);
        return stats;
      }

    if (prm.type == SolverParameters::Type::direct)
      {
        stats.method = "direct (Amesos_Mumps)";
        SolverControl                                control(1, 0);
        TrilinosWrappers::SolverDirect::AdditionalData data(false, "Amesos_Mumps");
        TrilinosWrappers::SolverDirect                 solver(control, data);
        timer.restart();
        solver.initialize(system.matrix);
        stats.setup_time = timer.wall_time();
        timer.restart();
        solver.solve(solution, system.rhs);
        stats.solve_time = timer.wall_time();
      }
    else
      {
        stats.iterative = true;
        stats.method = prm.rigid_body_null_space ?
                         "AMG-CG (ML, 6 rigid-body modes)" :
                         "AMG-CG (ML, 3 translations)";
        timer.restart();
        TrilinosWrappers::PreconditionAMG amg;
        stats.aggregation_threshold = setup_amg(system, system.matrix, prm, amg);
        stats.setup_time = timer.wall_time();

        timer.restart();
        SolverControl control(prm.max_iterations, prm.tolerance * rhs_norm, false, false);
        SolverCG<TrilinosWrappers::MPI::Vector> cg(control);
        try
          {
            cg.solve(system.matrix, solution, system.rhs, amg);
          }
        catch (const SolverControl::NoConvergence &e)
          {
            std::ostringstream o;
            o << "the static solve did not converge: CG stopped at 'Maximum iterations' = "
              << e.last_step << " with relative residual "
              << std::setprecision(2) << e.last_residual / rhs_norm << " (asked for "
              << prm.tolerance
              << "). Raise 'Maximum iterations' in subsection Solver, loosen "
                 "'Tolerance', or use 'Type = direct' for a small problem. A "
                 "stagnating residual often means a body is not fully "
                 "supported.";
            throw ComputationError(o.str());
          }
        stats.iterations = control.last_step();
        stats.solve_time = timer.wall_time();
      }

    // true residual of the condensed system (one SpMV, also timed)
    TrilinosWrappers::MPI::Vector r(system.rhs);
    timer.restart();
    system.matrix.vmult(r, solution);
    stats.spmv_time = timer.wall_time();
    r.sadd(-1., 1., system.rhs);
    stats.relative_residual = r.l2_norm() / rhs_norm;
    if (!(stats.relative_residual < 1e-6))
      {
        std::ostringstream o;
        o << "the static solve (" << stats.method
          << ") returned a solution with relative residual "
          << stats.relative_residual
          << "; the stiffness matrix is singular or badly conditioned. Check "
             "that every body is supported and that the materials are "
             "sensible.";
        throw ComputationError(o.str());
      }

    system.constraints.distribute(solution);
    return stats;
  }
} // namespace meshtie
