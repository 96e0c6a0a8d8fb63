#include <deal.II/base/mpi.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/memory_estimate.h>
#include <meshtie/solvers/cell_block_smoother.h>
#include <meshtie/solvers/solver_parameters.h>
#include <meshtie/solvers/solver_plan.h>
#include <meshtie/system/elastic_system.h>

#include <algorithm>

// The plan of a scene's solvers (see solver_plan.h): every automatic choice
// of subsections Solver and Modal analysis, by measurement (the figures
// below), and the entries' refusals that need no sizes.
namespace meshtie
{
  PlanSizes
  plan_sizes(const ElasticSystem &system)
  {
    PlanSizes s;
    s.n_dofs = system.dof_map.n_dofs();
    for (const auto &b : system.bodies)
      s.max_degree = std::max(s.max_degree, b->parameters.fe_degree);
    types::global_dof_index n_free = 0;
    for (const auto i : system.dof_map.locally_owned)
      if (!system.constraints.is_constrained(i))
        ++n_free;
    s.n_free    = Utilities::MPI::sum(n_free, system.comm);
    s.any_mixed = system.any_mixed();
    s.hanging =
      Utilities::MPI::logical_or(!system.hanging_lines.empty(), system.comm);
    s.max_aspect_ratio = max_cell_aspect_ratio(system);
    return s;
  }

  namespace
  {
    using Type  = SolverParameters::Type;
    using Inner = ModalParameters::InnerSolver;

    /** 'Inner solver = automatic' factorizes K - sigma M up to this many DoFs
     * (3e5). */
    constexpr auto direct_dof_limit =
      static_cast<types::global_dof_index>(modal_direct_dof_limit);

    /** The modal operator: matrix-free for 'Inner solver = matrix-free', or
     * 'automatic' above 3e5 DoFs without a mixed body; why. */
    bool
    modal_matrix_free(const PlanSizes       &s,
                      const ModalParameters &prm,
                      std::string           &why)
    {
      if (prm.inner_solver == Inner::matrix_free)
        {
          why = "'Inner solver = matrix-free'";
          return true;
        }
      if (prm.inner_solver != Inner::automatic)
        return false;
      if (s.n_dofs <= direct_dof_limit)
        {
          why =
            "at most 3e5 DoFs: one factorization of K - sigma M is the fastest";
          return false;
        }
      if (s.any_mixed)
        {
          why =
            "a body has the mixed u-p formulation, which the matrix-free operator does not";
          return false;
        }
      why = "more than 3e5 DoFs: a factorization would need tens of GB";
      return true;
    }

    /** The static operator ('Type'; 'automatic' by the sizes), with @p modal
     * a modal analysis on the assembled matrices; why. */
    bool
    static_matrix_free(const PlanSizes        &s,
                       const SolverParameters &prm,
                       const bool              modal,
                       std::string            &why)
    {
      if (s.any_mixed)
        {
          // (an explicit matrix-free solve is refused when the parameters
          // are read)
          why =
            "a body has the mixed u-p formulation, which the matrix-free operator does not";
          return false;
        }
      switch (prm.type)
        {
          case Type::direct:
          case Type::amg_cg:
            return false;
          case Type::matrix_free:
            // (a modal analysis or 'Preconditioner = stiffness matrix' with
            // it is refused when the parameters are read)
            why = "'Type = matrix-free'";
            return true;
          case Type::automatic:
            break;
        }
      using P = SolverParameters::Preconditioner;
      if (prm.preconditioner == P::p_multigrid)
        {
          why =
            "'Preconditioner = p-multigrid' smooths on the matrix-free operator";
          return true;
        }
      const auto n = s.n_dofs;
      if (modal)
        why = "the modal analysis needs the assembled stiffness matrix";
      else if (s.max_degree < 2)
        why = "p = 1: the assembled matrix is as cheap as the operator";
      else if (prm.preconditioner == P::stiffness)
        why = "'Preconditioner = stiffness matrix' needs the assembled matrix";
      else if (n >= 20000)
        {
          why = "static analysis, p = " + std::to_string(s.max_degree) + ", " +
                std::to_string(n) + " DoFs";
          return true;
        }
      // small: AMG on K is nearly a direct solve, unless the cells are
      // stretched (split cantilever, p = 3, 15333 DoFs, uniform cells of
      // aspect 3: 88 iterations, 8.1 s, against 20 and 0.9 s matrix-free
      // with the cell-block smoother; graded to aspect 17: 142, 8.4 s
      // against 21, 0.66 s)
      else if (s.max_aspect_ratio > 2)
        {
          why = "static analysis, p = " + std::to_string(s.max_degree) + ", " +
                std::to_string(n) + " DoFs, cells of aspect ratio up to " +
                num(s.max_aspect_ratio, 3) +
                " (AMG on the assembled matrix is slow on stretched cells)";
          return true;
        }
      else
        why =
          "fewer than 20000 DoFs and no cell of aspect ratio above 2: AMG on "
          "the assembled matrix is nearly a direct solve";
      return false;
    }

    /** ML on the low-order refined matrix rather than on K ('Preconditioner';
     * 'automatic': p >= 3 and at least 20000 DoFs; below, AMG on K is cheap
     * and, on few cells, nearly a direct solve: a plate of 4 cells, 4
     * iterations against 329 on its LOR matrix). */
    bool
    low_order_refined(const PlanSizes &s, const SolverParameters &prm)
    {
      using P = SolverParameters::Preconditioner;
      if (prm.preconditioner != P::automatic)
        return prm.preconditioner == P::low_order_refined;
      return s.max_degree >= 3 && s.n_dofs >= 20000;
    }

    /** The Krylov-Schur basis of 'Number of blocks' x 'Block size' (the
     * automatic number of blocks for the asked modes and a few more). */
    unsigned int
    krylov_basis(const ModalParameters &prm)
    {
      return prm.n_blocks > 0 ?
               prm.n_blocks * prm.block_size :
               prm.block_size *
                 std::max(3u,
                          (2 * (prm.n_modes + std::max(4u, prm.n_modes / 4)) +
                           prm.block_size - 1) /
                              prm.block_size +
                            1);
    }

    /** The modal analysis's operator, inner solver and eigen-solver. */
    void
    plan_modes(const PlanSizes        &s,
               const SolverParameters &solver,
               const ModalParameters  &prm,
               SolverPlan             &plan)
    {
      using Plan    = SolverPlan;
      const bool mf = modal_matrix_free(s, prm, plan.modal_reason);
      plan.modal_operator =
        mf ? Plan::Operator::matrix_free : Plan::Operator::assembled;
      plan.n_free       = s.n_free;
      plan.krylov_basis = krylov_basis(prm);
      const bool direct = !mf && (prm.inner_solver == Inner::direct ||
                                  (prm.inner_solver == Inner::automatic &&
                                   s.n_dofs <= direct_dof_limit));
      plan.modal_inner  = mf     ? Plan::ModalInner::matrix_free :
                          direct ? Plan::ModalInner::direct :
                                   Plan::ModalInner::amg_cg;
      plan.modal_low_order_refined = low_order_refined(s, solver);
      // the Krylov basis must be smaller than the free DoFs; small models
      // (automatic choice) or models too small for the basis go dense (every
      // eigenpair: 8.1 s at 1404 free DoFs, where Krylov-Schur with MUMPS
      // takes a fraction of a second, so only up to 400)
      plan.dense_by_size =
        prm.inner_solver == Inner::automatic && s.n_free <= 400;
      using Method = ModalParameters::EigenSolver;
      if (plan.dense_by_size ||
          (prm.n_blocks == 0 && plan.krylov_basis >= s.n_free))
        plan.eigen_solver = Plan::EigenSolver::dense;
      else if (!direct && (prm.method == Method::lobpcg ||
                           (prm.method == Method::automatic && mf)))
        // LOBPCG iterates on K x = lambda M x with a preconditioner of
        // K - sigma M, no inner solves: for the iterative inner solvers
        plan.eigen_solver = Plan::EigenSolver::lobpcg;
      else
        plan.eigen_solver = Plan::EigenSolver::krylov_schur;
    }
  } // namespace

  SolverPlan
  make_solver_plan(const PlanSizes        &s,
                   const SolverParameters &solver,
                   const ModalParameters  &modes,
                   const bool              statics,
                   const bool              modal,
                   const bool              force_matrix_free)
  {
    SolverPlan plan;
    using Plan = SolverPlan;
    if (modal)
      plan_modes(s, solver, modes, plan);
    const bool modal_mf = plan.modal_operator == Plan::Operator::matrix_free;
    // the static solve: the modal analysis may go without matrices (large
    // scenes); the static one then need not keep the assembled matrix for it
    const bool static_mf =
      statics &&
      static_matrix_free(s, solver, modal && !modal_mf, plan.static_reason);
    const bool mf = force_matrix_free || static_mf || (!statics && modal_mf);
    plan.op = mf ? Plan::Operator::matrix_free : Plan::Operator::assembled;
    if (statics)
      {
        using P = SolverParameters::Preconditioner;
        if (force_matrix_free || solver.type != Type::direct)
          plan.static_method = mf ? Plan::StaticMethod::matrix_free_cg :
                                    Plan::StaticMethod::amg_cg;
        else
          plan.static_method = Plan::StaticMethod::direct;
        // matrix-free: p-multigrid unless the low-order refined matrix is
        // asked for
        if (plan.static_method == Plan::StaticMethod::direct)
          plan.preconditioner = Plan::Preconditioner::none;
        else if (mf && (solver.preconditioner == P::p_multigrid ||
                        solver.preconditioner == P::automatic))
          plan.preconditioner = Plan::Preconditioner::p_multigrid;
        else if (mf || low_order_refined(s, solver))
          plan.preconditioner = Plan::Preconditioner::amg_low_order_refined;
        else
          plan.preconditioner = Plan::Preconditioner::amg_stiffness;
      }
    // the p-multigrid smoother's preconditioner: cell blocks on stretched
    // cells (on cubic cells they save iterations, not time: p = 4, 985527
    // DoFs, 10 against 15 iterations, 7.6 against 8.7 s on 1 rank, 5.0
    // against 4.7 s on 2). Not where a body has hanging nodes: the blocks do
    // not see their constraints (split cantilever, p = 4, three clamp cells
    // refined, 10125 DoFs: 143 iterations against 40 with point Jacobi)
    using Smoother       = SolverParameters::Smoother;
    plan.smoother        = solver.multigrid_smoother == Smoother::cell_blocks ||
                        (solver.multigrid_smoother == Smoother::automatic &&
                         !s.hanging && s.max_aspect_ratio > 2) ?
                             Plan::Smoother::cell_blocks :
                             Plan::Smoother::point_jacobi;
    plan.smoother_degree = solver.smoother_degree > 0 ? solver.smoother_degree :
                           s.max_degree <= 4          ? 4 :
                                                        s.max_degree + 2;
    return plan;
  }

  SolverPlan
  make_solver_plan(const ElasticSystem    &system,
                   const SolverParameters &solver,
                   const ModalParameters  &modes,
                   const bool              statics,
                   const bool              modal,
                   const bool              force_matrix_free)
  {
    return make_solver_plan(
      plan_sizes(system), solver, modes, statics, modal, force_matrix_free);
  }

  MemoryBudget
  planned_memory_budget(const SolverParameters &solver,
                        const ModalParameters  &modes,
                        const bool              statics,
                        const bool              modal,
                        const bool              any_mixed)
  {
    MemoryBudget budget;
    // the static solve matrix-free where p >= 2 (automatic: unless the
    // stiffness matrix's AMG is asked for; small scenes, which the plan
    // assembles, cost little either way)
    budget.matrix_free =
      statics && !modal &&
      (solver.type == Type::matrix_free ||
       (solver.type == Type::automatic &&
        solver.preconditioner != SolverParameters::Preconditioner::stiffness));
    budget.low_order_refined =
      solver.preconditioner ==
      SolverParameters::Preconditioner::low_order_refined;
    // a matrix-free modal analysis is estimated as one: explicit, or
    // automatic (no mixed body, more than modal_direct_dof_limit DoFs)
    if (modal && (!statics || budget.matrix_free))
      {
        if (modes.inner_solver == Inner::matrix_free)
          budget.matrix_free_modes = modes.n_modes;
        else if (modes.inner_solver == Inner::automatic && !any_mixed)
          budget.automatic_modes = modes.n_modes;
      }
    // a direct factorization costs more than the matrix it factors
    budget.direct = (statics && solver.type == Type::direct) ||
                    (modal && modes.inner_solver == Inner::direct);
    budget.automatic_direct = modal && modes.inner_solver == Inner::automatic;
    return budget;
  }

  void
  SolverPlan::check_modal(const ModalParameters &prm) const
  {
    const bool matrix_free = modal_operator == Operator::matrix_free;
    MESHTIE_REQUIRE(
      eigen_solver != EigenSolver::dense || !matrix_free,
      "subsection 'Modal analysis': the model has only " +
        std::to_string(n_free) + " free DoFs, too few for a Krylov basis of " +
        std::to_string(krylov_basis) +
        " vectors; such models take every mode from a dense solve of the "
        "assembled matrices, which 'Inner solver = matrix-free' does not "
        "have. Set 'Inner solver = automatic'.");
    if (eigen_solver == EigenSolver::dense)
      return;
    const bool automatic = prm.inner_solver == Inner::automatic;
    MESHTIE_REQUIRE(
      !(modal_inner == ModalInner::direct &&
        prm.method == ModalParameters::EigenSolver::lobpcg),
      "subsection 'Modal analysis': 'Eigen-solver = LOBPCG' needs a "
      "preconditioner of K - sigma M, which the direct inner solver (" +
        std::string(automatic ? "the automatic choice up to "
                                "3e5 DoFs" :
                                "'Inner solver = direct'") +
        ") does not give. Set 'Inner solver = matrix-free' or 'AMG-CG', or "
        "'Eigen-solver = automatic'.");
  }

  void
  check_solver_entries(const SolverParameters &solver,
                       const ModalParameters  &modes,
                       const bool              statics,
                       const bool              modal)
  {
    MESHTIE_REQUIRE(
      solver.type != SolverParameters::Type::matrix_free ||
        solver.preconditioner != SolverParameters::Preconditioner::stiffness,
      "Subsection Solver: 'Type = matrix-free' stores no stiffness matrix, "
      "so ML's AMG cannot be built on it ('Preconditioner = stiffness "
      "matrix'). Set 'Preconditioner = low-order refined' or 'automatic', "
      "or 'Type = AMG-CG'.");
    MESHTIE_REQUIRE(
      solver.preconditioner != SolverParameters::Preconditioner::p_multigrid ||
        solver.type == SolverParameters::Type::matrix_free ||
        solver.type == SolverParameters::Type::automatic,
      "Subsection Solver: 'Preconditioner = p-multigrid' smooths on the "
      "matrix-free operator, so it needs 'Type = matrix-free' or "
      "'automatic' (found 'Type = " +
        std::string(solver.type == SolverParameters::Type::direct ? "direct" :
                                                                    "AMG-CG") +
        "'). Use 'Preconditioner = low-order refined' or 'automatic' otherwise.");
    // the static solver's choice and tolerance act on the static solve only
    // (the eigen-solver's inner solve and tolerance are in 'Modal analysis')
    MESHTIE_REQUIRE(
      statics || solver.type == SolverParameters::Type::automatic,
      std::string("Subsection Solver: 'Type = ") +
        (solver.type == SolverParameters::Type::direct ? "direct" :
         solver.type == SolverParameters::Type::amg_cg ? "AMG-CG" :
                                                         "matrix-free") +
        "' chooses the solver of the static analysis, and this run has none "
        "('Analysis = modal'). Remove the entry; the eigen-solver's inner "
        "solve is 'Inner solver' in subsection Modal analysis.");
    MESHTIE_REQUIRE(
      statics || solver.automatic_tolerance,
      "Subsection Solver: 'Tolerance = " + num(solver.tolerance) +
        "' is the tolerance of the static solve, and this run has none "
        "('Analysis = modal'). Remove the entry; the eigen-solver's is "
        "'Tolerance' in subsection Modal analysis.");
    {
      // the smoother's entries act on the p-multigrid of a matrix-free solve
      const bool static_pmg =
        statics &&
        (solver.type == SolverParameters::Type::matrix_free ||
         solver.type == SolverParameters::Type::automatic) &&
        (solver.preconditioner ==
           SolverParameters::Preconditioner::p_multigrid ||
         solver.preconditioner == SolverParameters::Preconditioner::automatic);
      const bool modal_pmg =
        modal &&
        (modes.inner_solver == ModalParameters::InnerSolver::matrix_free ||
         modes.inner_solver == ModalParameters::InnerSolver::automatic);
      const bool explicit_smoother =
        solver.multigrid_smoother != SolverParameters::Smoother::automatic ||
        solver.smoother_degree > 0;
      MESHTIE_REQUIRE(
        !explicit_smoother || static_pmg || modal_pmg,
        std::string("Subsection Solver: '") +
          (solver.smoother_degree > 0 ? "Multigrid smoother degree" :
                                        "Multigrid smoother") +
          "' sets the smoother of the p-multigrid preconditioner of the "
          "matrix-free solver, which this run does not use (" +
          (!statics && !modal_pmg ?
             std::string("the modal inner solver is '") +
               ModalParameters::name(modes.inner_solver) + "'" :
           solver.type == SolverParameters::Type::direct ?
             "'Type = direct'" :
           solver.type == SolverParameters::Type::amg_cg ?
             "'Type = AMG-CG'" :
             "'Preconditioner' is not p-multigrid") +
          "). Remove the entry, or set 'Type = matrix-free' (or automatic) and "
          "'Preconditioner = p-multigrid' (or automatic).");
    }
    MESHTIE_REQUIRE(
      !modal || modes.method != ModalParameters::EigenSolver::lobpcg ||
        modes.inner_solver != ModalParameters::InnerSolver::direct,
      "Subsection 'Modal analysis': 'Eigen-solver = LOBPCG' iterates with a "
      "preconditioner of K - sigma M, and 'Inner solver = direct' gives none. "
      "Set 'Inner solver = matrix-free' or 'AMG-CG' (or 'automatic' above 3e5 DoFs), "
      "or 'Eigen-solver = Krylov-Schur'.");
  }
} // namespace meshtie
