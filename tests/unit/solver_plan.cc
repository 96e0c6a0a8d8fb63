// The solver plan (solvers/solver_plan.h) from sizes alone: each automatic
// choice of subsections Solver and Modal analysis against the rule it states
// (assembled at p = 1, matrix-free from 20000 DoFs at p >= 2 or on stretched
// cells, AMG for a mixed body, matrix-free modes with LOBPCG above 3e5 DoFs,
// the dense solve up to 400 free DoFs, cell blocks on stretched cells without
// hanging nodes), and the explicit entries obeyed.

#include <meshtie/solvers/solver_parameters.h>
#include <meshtie/solvers/solver_plan.h>

#include "check.h"

using namespace meshtie;

namespace
{
  PlanSizes
  sizes(const types::global_dof_index n,
        const unsigned int            p,
        const double                  aspect = 1)
  {
    PlanSizes s;
    s.n_dofs           = n;
    s.n_free           = n;
    s.max_degree       = p;
    s.max_aspect_ratio = aspect;
    return s;
  }
} // namespace

int
main()
{
  using Plan = SolverPlan;
  const SolverParameters solver;
  const ModalParameters  modes;

  // ---- static, automatic
  Plan plan = make_solver_plan(sizes(50000, 1), solver, modes, true, false);
  unit::check(plan.op == Plan::Operator::assembled &&
                plan.static_method == Plan::StaticMethod::amg_cg &&
                plan.preconditioner == Plan::Preconditioner::amg_stiffness,
              "p = 1, 50000 DoFs: AMG-CG on the assembled matrix");
  plan = make_solver_plan(sizes(50000, 3), solver, modes, true, false);
  unit::check(plan.op == Plan::Operator::matrix_free &&
                plan.static_method == Plan::StaticMethod::matrix_free_cg &&
                plan.preconditioner == Plan::Preconditioner::p_multigrid &&
                plan.smoother == Plan::Smoother::point_jacobi &&
                plan.smoother_degree == 4,
              "p = 3, 50000 DoFs, cubic cells: matrix-free CG, p-multigrid, "
              "Chebyshev-Jacobi of degree 4");
  plan = make_solver_plan(sizes(5000, 3), solver, modes, true, false);
  unit::check(plan.op == Plan::Operator::assembled &&
                plan.preconditioner == Plan::Preconditioner::amg_stiffness,
              "p = 3, 5000 DoFs, cubic cells: AMG on K");
  plan = make_solver_plan(sizes(5000, 6, 17), solver, modes, true, false);
  unit::check(plan.op == Plan::Operator::matrix_free &&
                plan.smoother == Plan::Smoother::cell_blocks &&
                plan.smoother_degree == 8,
              "p = 6, 5000 DoFs, cells of aspect 17: matrix-free, cell blocks, "
              "degree p + 2");
  PlanSizes hanging = sizes(5000, 3, 17);
  hanging.hanging   = true;
  plan              = make_solver_plan(hanging, solver, modes, true, false);
  unit::check(plan.smoother == Plan::Smoother::point_jacobi,
              "hanging nodes: point Jacobi (the blocks do not see them)");
  PlanSizes mixed = sizes(50000, 3);
  mixed.any_mixed = true;
  plan            = make_solver_plan(mixed, solver, modes, true, false);
  unit::check(plan.op == Plan::Operator::assembled &&
                plan.static_method == Plan::StaticMethod::amg_cg &&
                !plan.static_reason.empty(),
              "a mixed body: assembled, AMG, with its reason");
  plan = make_solver_plan(sizes(50000, 3), solver, modes, true, false, true);
  unit::check(plan.static_method == Plan::StaticMethod::matrix_free_cg,
              "forced matrix-free (the estimate's two levels): matrix-free CG");

  // ---- static, explicit
  SolverParameters direct;
  direct.type = SolverParameters::Type::direct;
  plan        = make_solver_plan(sizes(50000, 3), direct, modes, true, false);
  unit::check(plan.op == Plan::Operator::assembled &&
                plan.static_method == Plan::StaticMethod::direct &&
                plan.preconditioner == Plan::Preconditioner::none,
              "'Type = direct': the factorization, no preconditioner");
  SolverParameters lor;
  lor.preconditioner = SolverParameters::Preconditioner::low_order_refined;
  plan = make_solver_plan(sizes(50000, 3), lor, modes, true, false);
  unit::check(plan.op == Plan::Operator::matrix_free &&
                plan.preconditioner ==
                  Plan::Preconditioner::amg_low_order_refined,
              "'Preconditioner = low-order refined': ML on the LOR matrix");

  // ---- modes, automatic
  plan = make_solver_plan(sizes(50000, 3), solver, modes, false, true);
  unit::check(plan.op == Plan::Operator::assembled &&
                plan.modal_inner == Plan::ModalInner::direct &&
                plan.eigen_solver == Plan::EigenSolver::krylov_schur,
              "modes, 50000 DoFs: Krylov-Schur with the direct inner solve");
  plan = make_solver_plan(sizes(400000, 3), solver, modes, false, true);
  unit::check(plan.op == Plan::Operator::matrix_free &&
                plan.modal_inner == Plan::ModalInner::matrix_free &&
                plan.eigen_solver == Plan::EigenSolver::lobpcg,
              "modes, 4e5 DoFs: matrix-free, LOBPCG");
  mixed.n_dofs = mixed.n_free = 400000;
  plan = make_solver_plan(mixed, solver, modes, false, true);
  unit::check(
    plan.op == Plan::Operator::assembled &&
      plan.modal_inner == Plan::ModalInner::amg_cg,
    "modes, 4e5 DoFs, a mixed body: AMG-CG on the assembled matrices");
  plan = make_solver_plan(sizes(300, 2), solver, modes, false, true);
  unit::check(plan.eigen_solver == Plan::EigenSolver::dense &&
                plan.dense_by_size,
              "modes, 300 free DoFs: every mode from the dense solve");
  plan = make_solver_plan(sizes(400000, 3), solver, modes, true, true);
  unit::check(plan.op == Plan::Operator::matrix_free &&
                plan.static_method == Plan::StaticMethod::matrix_free_cg,
              "static and modal, 4e5 DoFs: both matrix-free on one operator");

  // ---- modes, explicit
  ModalParameters mf;
  mf.inner_solver = ModalParameters::InnerSolver::matrix_free;
  mf.method       = ModalParameters::EigenSolver::krylov_schur;
  plan            = make_solver_plan(sizes(50000, 3), solver, mf, false, true);
  unit::check(plan.modal_inner == Plan::ModalInner::matrix_free &&
                plan.eigen_solver == Plan::EigenSolver::krylov_schur,
              "'Inner solver = matrix-free', 'Eigen-solver = Krylov-Schur'");
  return unit::finish();
}
