/**
 * The solvers of one scene, decided once: the stiffness operator (assembled
 * or matrix-free), the static method and its preconditioner, the smoother
 * of the p-multigrid, the modal inner solver and the eigen-solver, each with
 * the reason of an automatic choice. Made from the entries of subsections
 * `Solver` and `Modal analysis` and the scene's sizes, once its constraints
 * are known (Simulator::assemble_system); assembly, the dry run, the static
 * solve and the modal solve read it and decide nothing again; the memory
 * estimate, made before the sizes exist, reads planned_memory_budget(),
 * written beside the plan's rules. The entries'
 * refusals that need no sizes (a matrix-free solve with the stiffness
 * matrix's AMG, LOBPCG with a direct inner solve, ...) are
 * check_solver_entries(), run when the parameters are read.
 */
#ifndef meshtie_solvers_solver_plan_h
#define meshtie_solvers_solver_plan_h

#include <deal.II/base/types.h>

#include <string>

namespace meshtie
{
  using namespace dealii;

  class ElasticSystem;
  struct MemoryBudget;
  struct SolverParameters;
  struct ModalParameters;

  /** What the plan is made from: the scene's sizes (collective figures). */
  struct PlanSizes
  {
    types::global_dof_index n_dofs = 0;
    /** DoFs that are neither fixed nor tied (one mode each). */
    types::global_dof_index n_free = 0;
    /** The highest polynomial degree of the bodies. */
    unsigned int max_degree = 1;
    /** A body has the mixed u-p formulation. */
    bool any_mixed = false;
    /** A body has hanging nodes (locally refined cells). */
    bool hanging = false;
    /** The largest ratio of a cell's extents (max_cell_aspect_ratio()). */
    double max_aspect_ratio = 1;
  };

  /** The sizes of @p system (collective). */
  PlanSizes
  plan_sizes(const ElasticSystem &system);

  struct SolverPlan
  {
    enum class Operator
    {
      assembled,
      matrix_free
    };
    enum class StaticMethod
    {
      /** No static analysis. */
      none,
      direct,
      /** ML's AMG as preconditioner (GMRES on the saddle point of a mixed
       * body). */
      amg_cg,
      matrix_free_cg
    };
    /** What preconditions the static CG (and the modal inner AMG-CG). */
    enum class Preconditioner
    {
      none,
      amg_stiffness,
      amg_low_order_refined,
      p_multigrid
    };
    enum class Smoother
    {
      point_jacobi,
      cell_blocks
    };
    enum class ModalInner
    {
      /** No modal analysis, or every mode from the dense solve. */
      none,
      direct,
      amg_cg,
      matrix_free
    };
    enum class EigenSolver
    {
      none,
      dense,
      krylov_schur,
      lobpcg
    };

    /** The operator assembly builds: matrix-free where the static solve is,
     * or the modal analysis alone is. */
    Operator op = Operator::assembled;

    StaticMethod static_method = StaticMethod::none;
    /** Why, where 'Type = automatic' chose the static operator (op), or
     * where the choice is forced (a mixed body, 'Preconditioner =
     * p-multigrid'). */
    std::string static_reason;
    /** The static CG's preconditioner (p-multigrid on the matrix-free
     * operator, else ML). */
    Preconditioner preconditioner = Preconditioner::none;

    /** The p-multigrid smoother, wherever a p-multigrid is built (static or
     * modal): Chebyshev of this degree, preconditioned by point Jacobi or
     * the cell blocks. */
    Smoother     smoother        = Smoother::point_jacobi;
    unsigned int smoother_degree = 4;

    /** The modal operator; why, where 'Inner solver = automatic' chose it. */
    Operator    modal_operator = Operator::assembled;
    std::string modal_reason;
    ModalInner  modal_inner = ModalInner::none;
    /** An AMG-CG inner solve builds ML on the low-order refined K - sigma M
     * (else on K - sigma M). */
    bool        modal_low_order_refined = false;
    EigenSolver eigen_solver            = EigenSolver::none;
    /** The dense solve was the automatic choice for a small model (at most
     * 400 free DoFs), not forced by a Krylov basis as large as the model. */
    bool dense_by_size = false;
    /** The free DoFs and the Krylov basis (for the refusals of the modal
     * solve). */
    types::global_dof_index n_free       = 0;
    unsigned int            krylov_basis = 0;

    /** The modal solve's refusals of this plan: LOBPCG with the automatic
     * direct inner solve, a dense solve without assembled matrices. */
    void
    check_modal(const ModalParameters &parameters) const;
  };

  /**
   * The plan of a scene of @p sizes for the entries @p solver and @p modes,
   * with a static (@p statics) and/or a modal analysis (@p modal);
   * @p force_matrix_free: the operator is matrix-free whatever 'Type' says
   * (the two-level solve of an error estimate).
   */
  SolverPlan
  make_solver_plan(const PlanSizes        &sizes,
                   const SolverParameters &solver,
                   const ModalParameters  &modes,
                   bool                    statics,
                   bool                    modal,
                   bool                    force_matrix_free = false);

  /** The plan of @p system (plan_sizes() and make_solver_plan()). */
  SolverPlan
  make_solver_plan(const ElasticSystem    &system,
                   const SolverParameters &solver,
                   const ModalParameters  &modes,
                   bool                    statics,
                   bool                    modal,
                   bool                    force_matrix_free = false);

  /**
   * What the plan will be, for the memory estimate made before the sizes
   * are known (each body checked before its mesh is refined): the choices
   * the plan makes whatever the sizes, and those it makes by the DoFs
   * (the modal inner solver: direct up to modal_direct_dof_limit), which
   * the estimate applies to the DoFs it estimates. @p any_mixed: a body's
   * material has the mixed u-p formulation.
   */
  MemoryBudget
  planned_memory_budget(const SolverParameters &solver,
                        const ModalParameters  &modes,
                        bool                    statics,
                        bool                    modal,
                        bool                    any_mixed);

  /** 'Solver' and 'Modal analysis' against each other and the analyses:
   * the refusals that need no sizes (InputError). */
  void
  check_solver_entries(const SolverParameters &solver,
                       const ModalParameters  &modes,
                       bool                    statics,
                       bool                    modal);
} // namespace meshtie

#endif
