/**
 * Subsections `Solver` and `Modal analysis`: the parameters of the static and
 * modal solvers, declared, parsed and checked next to the solvers that use
 * them.
 */
#ifndef meshtie_solvers_solver_parameters_h
#define meshtie_solvers_solver_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>

#include <limits>
#include <string>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  /** Subsection `Solver`: the static linear solver. */
  struct SolverParameters
  {
    enum class Type
    {
      automatic,
      amg_cg,
      matrix_free,
      direct
    };
    Type type = Type::automatic;
    /** What ML's AMG is built on: the stiffness matrix, or its low-order
     * refined version. */
    enum class Preconditioner
    {
      automatic,
      stiffness,
      low_order_refined,
      p_multigrid
    };
    Preconditioner preconditioner = Preconditioner::automatic;
    /** 'Tolerance': the relative residual CG stops at (1e-10 where
     * 'automatic'). */
    double tolerance = 1e-10;
    /**
     * 'Tolerance = automatic': the solve's algebraic error is held below 1/20
     * of the estimated discretisation error (the run sets energy_target).
     */
    bool automatic_tolerance = true;
    /** CG stops once its estimated relative algebraic error in energy is below
     * this (0: never). */
    double       energy_target  = 0;
    unsigned int max_iterations = 2000;
    /** Negative means automatic: 1e-3 for p = 1, 0.02 for p >= 2. */
    double       aggregation_threshold = -1;
    unsigned int smoother_sweeps       = 2;
    /** p-multigrid: degree of the Chebyshev smoother on the matrix-free level
     * (0: by p). */
    unsigned int smoother_degree = 0;
    /** p-multigrid: what the Chebyshev smoother is preconditioned with. */
    enum class Smoother
    {
      automatic,
      point_jacobi,
      cell_blocks
    };
    Smoother multigrid_smoother    = Smoother::automatic;
    bool     rigid_body_null_space = true;
    /** Seconds between progress lines of a long CG solve (0: none; none in test
     * mode). */
    double progress_interval = 10;

    static void
    declare_parameters(ParameterHandler &prm);
    void
    parse_parameters(ParameterHandler &prm);
  };

  /** Subsection `Modal analysis`: natural modes by Krylov-Schur with
   * shift-invert. */
  struct ModalParameters
  {
    unsigned int n_modes = 10;
    /** Shift sigma in (rad/s)^2; NaN: automatic (below zero, so free assemblies
     * work). */
    double       shift        = std::numeric_limits<double>::quiet_NaN();
    bool         lumped_mass  = false;
    double       tolerance    = 1e-8;
    unsigned int block_size   = 3;
    unsigned int n_blocks     = 0;
    unsigned int max_restarts = 100;
    /** How (K - sigma M) y = M x is solved ('Inner solver'). */
    enum class InnerSolver
    {
      automatic,
      direct,
      amg_cg,
      matrix_free
    };
    InnerSolver inner_solver = InnerSolver::automatic;
    /** 'Eigen-solver'. */
    enum class EigenSolver
    {
      automatic,
      krylov_schur,
      lobpcg
    };
    EigenSolver method = EigenSolver::automatic;
    /** `Mode stresses`: per elastic mode and body the stress extremes of the
     * mass-normalized shape. */
    bool mode_stresses = false;

    static void
    declare_parameters(ParameterHandler &prm);
    void
    parse_parameters(ParameterHandler &prm);
    /** The entries' spelling of a choice ("automatic", "AMG-CG", "LOBPCG",
     * ...). */
    static std::string
    name(InnerSolver choice);
    static std::string
    name(EigenSolver choice);
  };
} // namespace meshtie

#endif
