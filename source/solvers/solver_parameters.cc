#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/solvers/solver_parameters.h>

#include <cmath>

namespace meshtie
{
  // ------------------------------------------------------------ Solver
  void
  SolverParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Solver");
    prm.declare_entry(
      "Type",
      "automatic",
      Patterns::Selection("automatic|AMG-CG|matrix-free|direct"),
      "'AMG-CG': conjugate gradients on the assembled stiffness "
      "matrix, preconditioned by Trilinos ML algebraic multigrid with "
      "the six rigid-body modes as near-null space. 'matrix-free': "
      "conjugate gradients on the stiffness operator evaluated cell by "
      "cell (sum factorization, no stiffness matrix is stored: a "
      "fraction of the memory and, at p >= 2, faster), preconditioned "
      "by p-multigrid ('Preconditioner'); static analyses only. "
      "'direct': a sparse LU factorization (Amesos MUMPS), robust and "
      "fast for small problems. 'automatic': matrix-free for a static "
      "analysis where some body has p >= 2 and the system has at least "
      "20000 DoFs or some cell an aspect ratio above 2, AMG-CG "
      "otherwise (the run says which and why).");
    prm.declare_entry(
      "Preconditioner",
      "automatic",
      Patterns::Selection(
        "automatic|stiffness matrix|low-order refined|p-multigrid"),
      "What preconditions CG. 'stiffness matrix': ML's algebraic "
      "multigrid on K itself (AMG-CG only). 'low-order refined': ML on "
      "trilinear elements on the sub-cells between the Gauss-Lobatto "
      "nodes of every cell, on the same DoFs and constraints "
      "(spectrally equivalent to K independently of p: the CG "
      "iterations do not grow much with p, and its set-up is cheaper). "
      "'p-multigrid' (matrix-free only): Chebyshev smoothing on the "
      "matrix-free operator and ML on the trilinear field of the same "
      "cells (the Galerkin product of the condensed system, ties "
      "included): no matrix of the size of the fine system is stored. "
      "'automatic': p-multigrid for the matrix-free operator; for "
      "AMG-CG the low-order refined matrix where some body has p >= 3 "
      "and the system has at least 20000 DoFs, K otherwise (measured "
      "in the README).");
    prm.declare_entry(
      "Multigrid smoother degree",
      "0",
      Patterns::Integer(0, 20),
      "'Preconditioner = p-multigrid': degree of the Chebyshev "
      "smoother (matrix-free products per smoothing step). 0: 4 "
      "where every body has p <= 4, p + 2 for the largest p above "
      "(measured: fewest iterations per time at p <= 4, iterations "
      "within 1.4 x those of p = 2 at p = 6).");
    prm.declare_entry(
      "Multigrid smoother",
      "automatic",
      Patterns::Selection("automatic|point Jacobi|cell blocks"),
      "'Preconditioner = p-multigrid': what preconditions the "
      "Chebyshev smoother. 'point Jacobi': the diagonal. 'cell "
      "blocks': every cell's block of the operator (by displacement "
      "component, with its neighbours' end entries), inverted by fast "
      "diagonalization; robust on stretched cells (graded meshes). "
      "'automatic': cell blocks where some cell has an aspect ratio "
      "(of its extents) above 2, point Jacobi otherwise (measured: on "
      "the split cantilever at p = 4, 25 / 35 / 76 iterations on "
      "uniform (aspect 3) / aspect-84 / aspect-270 meshes instead of "
      "46 / 161 / 298; on cubic cells the cell blocks save iterations "
      "but not time).");
    prm.declare_entry(
      "Tolerance",
      "automatic",
      Patterns::Anything(),
      "'automatic': the solve's algebraic error is held below 1/20 "
      "of the estimated discretisation error (subsection Error "
      "estimate): CG stops on its own estimate of its error in the "
      "energy norm, first at 1e-9 of the solution's energy norm, "
      "then, once the error estimate is known, at 1/20 of the "
      "smallest estimated relative error of the energy, the probes "
      "and the reactions (the scene at p + 1 solved the same way); "
      "never beyond a relative residual of 1e-10. Without an error "
      "estimate, and for the direct solver, a relative residual of "
      "1e-10 or the round-off floor of f - K u. A number: the solve "
      "must bring the true residual |f - K u| of the condensed "
      "system below this fraction of |f|: CG stops there and is "
      "restarted from its solution while the true residual is above "
      "it; the direct solver refines its solution with the same "
      "factorization. A solve that cannot reach it fails and says "
      "what it reached.");
    prm.declare_entry("Maximum iterations",
                      "2000",
                      Patterns::Integer(1, 1000000),
                      "AMG-CG: the run fails if CG has not converged after "
                      "this many iterations.");
    prm.declare_entry("Aggregation threshold",
                      "-1",
                      Patterns::Double(-1, 1),
                      "ML aggregation threshold; -1 chooses 1e-3 for "
                      "polynomial degree 1 and 0.02 for higher degrees "
                      "(measured best).");
    prm.declare_entry("Smoother sweeps",
                      "2",
                      Patterns::Integer(1, 10),
                      "Degree of ML's Chebyshev smoother.");
    prm.declare_entry(
      "Progress interval",
      "10",
      Patterns::Double(0),
      "AMG-CG: a line with the iteration and the relative residual "
      "every this many seconds of a long solve, so that a batch job "
      "shows it is alive (0: none; none in test mode).");
    prm.declare_entry("Rigid-body near-null space",
                      "true",
                      Patterns::Bool(),
                      "Give ML the six rigid-body modes (three translations, "
                      "three rotations); false gives it the three "
                      "translations only (for comparison; much slower).");
    prm.leave_subsection();
  }

  void
  SolverParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Solver");
    const std::string t   = prm.get("Type");
    type                  = t == "direct"      ? Type::direct :
                            t == "AMG-CG"      ? Type::amg_cg :
                            t == "matrix-free" ? Type::matrix_free :
                                                 Type::automatic;
    const std::string pre = prm.get("Preconditioner");
    preconditioner =
      pre == "stiffness matrix"  ? Preconditioner::stiffness :
      pre == "low-order refined" ? Preconditioner::low_order_refined :
      pre == "p-multigrid"       ? Preconditioner::p_multigrid :
                                   Preconditioner::automatic;
    smoother_degree      = prm.get_integer("Multigrid smoother degree");
    const std::string sm = prm.get("Multigrid smoother");
    multigrid_smoother   = sm == "point Jacobi" ? Smoother::point_jacobi :
                           sm == "cell blocks"  ? Smoother::cell_blocks :
                                                  Smoother::automatic;
    {
      const std::string t = Utilities::trim(prm.get("Tolerance"));
      automatic_tolerance = t == "automatic";
      tolerance           = 1e-10;
      if (!automatic_tolerance)
        {
          std::size_t end = 0;
          bool        ok  = !t.empty();
          try
            {
              tolerance = std::stod(t, &end);
            }
          catch (const std::exception &)
            {
              ok = false;
            }
          if (!ok || end != t.size() || !(tolerance >= 1e-16 && tolerance <= 1))
            throw InputError(
              "subsection Solver: 'Tolerance = " + t +
              "' is neither 'automatic' nor a number in [1e-16, 1]. Give "
              "'automatic' (the algebraic error held below 1/20 of the "
              "estimated discretisation error) or a relative residual such "
              "as 1e-10.");
        }
    }
    max_iterations        = prm.get_integer("Maximum iterations");
    aggregation_threshold = prm.get_double("Aggregation threshold");
    smoother_sweeps       = prm.get_integer("Smoother sweeps");
    rigid_body_null_space = prm.get_bool("Rigid-body near-null space");
    progress_interval     = prm.get_double("Progress interval");
    prm.leave_subsection();
  }

  // ------------------------------------------------------------ Modal
  void
  ModalParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Modal analysis");
    prm.declare_entry(
      "Number of modes",
      "10",
      Patterns::Integer(1, 1000),
      "How many natural modes (lowest frequencies, rigid-body modes "
      "included) to compute.");
    prm.declare_entry(
      "Shift",
      "automatic",
      Patterns::Anything(),
      "Shift sigma of the shift-invert transformation (K - sigma "
      "M)^-1 M, in (rad/s)^2, or 'automatic': a small negative value "
      "(-1e-3 of the square of the lowest longitudinal wave "
      "frequency pi c / L of the assembly), so that free assemblies "
      "with a singular stiffness work. 'auto' is accepted for "
      "'automatic' (the spelling of earlier versions).");
    prm.declare_entry(
      "Mass matrix",
      "consistent",
      Patterns::Selection("consistent|spectral"),
      "'consistent': Gauss quadrature of p+1 points per direction. "
      "'spectral': Gauss-Lobatto quadrature collocated with the "
      "nodes, hence a diagonal (lumped) mass matrix.");
    prm.declare_entry(
      "Tolerance",
      "1e-8",
      Patterns::Double(1e-14, 1e-2),
      "Convergence tolerance of the Krylov-Schur iteration (relative "
      "residual of the transformed eigenproblem).");
    prm.declare_entry(
      "Mode stresses",
      "false",
      Patterns::Bool(),
      "true: for every elastic mode, per body the largest von Mises "
      "stress and the extreme principal stresses, and where they are, "
      "of the mass-normalized mode shape (phi^T M phi = 1): the stress "
      "per unit modal coordinate (stress / sqrt(mass); times a mode's "
      "modal coordinate from a response analysis it is that mode's "
      "stress). In the log and summary.json ('stress' of each mode). "
      "The principal stresses' signs follow the shape's arbitrary sign.");
    prm.declare_entry(
      "Block size",
      "3",
      Patterns::Integer(1, 64),
      "Block size of the block Krylov-Schur method: the largest "
      "multiplicity of an eigenvalue it is sure to find in full. "
      "Symmetric parts on symmetric meshes have exactly repeated "
      "frequencies (a cube: pairs and triples); with 1, a triple "
      "was measured to come out as two of its modes and the next "
      "frequency. Raise it for parts of higher symmetry.");
    prm.declare_entry(
      "Number of blocks",
      "0",
      Patterns::Integer(0, 10000),
      "Blocks of the Krylov basis; 0 chooses twice the number of modes "
      "divided by the block size (at least 3).");
    prm.declare_entry(
      "Inner solver",
      "automatic",
      Patterns::Selection("automatic|auto|direct|AMG-CG|matrix-free"),
      "How each step solves (K - sigma M) y = M x. 'direct': one Amesos "
      "MUMPS factorization reused by every step (much faster than AMG-CG, "
      "but memory-hungry: 5 GB at 1.3e5 DoFs, 21 GB at 4.3e5 DoFs, p = 2/3). "
      "'AMG-CG': conjugate gradients with ML AMG (rigid-body near-null "
      "space, settings of subsection Solver) on the assembled matrices to "
      "1e-3 of 'Tolerance'. 'matrix-free': no matrix of the system's size "
      "(K and M as matrix-free operators, the spectral mass as a diagonal), "
      "CG with p-multigrid on K - sigma M (its shift below zero, or below "
      "the lowest eigenvalue) to 1e-3 of 'Tolerance'; not with the mixed "
      "u-p formulation. 'automatic': direct up to 3e5 DoFs, matrix-free above "
      "(AMG-CG if a body is mixed); a model of at most 400 free DoFs gets "
      "every mode from a dense LAPACK solve instead (also with 'direct' or "
      "'AMG-CG' when the Krylov basis would not be smaller than its free "
      "DoFs). Rigid-body motions that the supports leave free and the ties "
      "reproduce are deflated exactly whatever the inner solver. 'auto' is "
      "accepted for 'automatic' (the spelling of earlier versions).");
    prm.declare_entry(
      "Eigen-solver",
      "automatic",
      Patterns::Selection("automatic|auto|Krylov-Schur|LOBPCG"),
      "'Krylov-Schur': block Krylov-Schur on the shift-inverted "
      "(K - sigma M)^-1 M, one inner solve per vector and step. 'LOBPCG': "
      "locally optimal block preconditioned conjugate gradients on "
      "K x = lambda M x with the preconditioner of K - sigma M (p-multigrid "
      "with the matrix-free inner solver, ML with AMG-CG; not with the "
      "direct one), no inner solves, one block of all computed modes. "
      "'automatic': LOBPCG for the matrix-free inner solver (2-6 x faster than its "
      "inner solves), Krylov-Schur otherwise. 'auto' is accepted for "
      "'automatic' (the spelling of earlier versions).");
    prm.declare_entry(
      "Maximum restarts",
      "100",
      Patterns::Integer(0, 100000),
      "The run fails if the modes have not converged after this many "
      "restarts (LOBPCG: 10 x this many iterations).");
    prm.leave_subsection();
  }

  void
  ModalParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Modal analysis");
    n_modes             = prm.get_integer("Number of modes");
    const std::string s = Utilities::trim(prm.get("Shift"));
    if (s == "automatic" || s == "auto")
      shift = std::numeric_limits<double>::quiet_NaN();
    else
      try
        {
          shift = Utilities::string_to_double(s);
        }
      catch (...)
        {
          throw InputError("Subsection 'Modal analysis', entry 'Shift': '" + s +
                           "' is neither 'automatic' nor a number.");
        }
    MESHTIE_REQUIRE(
      s == "automatic" || s == "auto" || std::isfinite(shift),
      "Subsection 'Modal analysis', entry 'Shift': '" + s +
        "' is not a finite number; give a finite shift in (rad/s)^2 or 'automatic'.");
    lumped_mass             = prm.get("Mass matrix") == "spectral";
    tolerance               = prm.get_double("Tolerance");
    block_size              = prm.get_integer("Block size");
    mode_stresses           = prm.get_bool("Mode stresses");
    n_blocks                = prm.get_integer("Number of blocks");
    max_restarts            = prm.get_integer("Maximum restarts");
    const std::string inner = prm.get("Inner solver");
    inner_solver            = inner == "direct"      ? InnerSolver::direct :
                              inner == "AMG-CG"      ? InnerSolver::amg_cg :
                              inner == "matrix-free" ? InnerSolver::matrix_free :
                                                       InnerSolver::automatic;
    const std::string eigen = prm.get("Eigen-solver");
    method = eigen == "Krylov-Schur" ? EigenSolver::krylov_schur :
             eigen == "LOBPCG"       ? EigenSolver::lobpcg :
                                       EigenSolver::automatic;
    prm.leave_subsection();
  }

  std::string
  ModalParameters::name(const InnerSolver choice)
  {
    switch (choice)
      {
        case InnerSolver::direct:
          return "direct";
        case InnerSolver::amg_cg:
          return "AMG-CG";
        case InnerSolver::matrix_free:
          return "matrix-free";
        default:
          return "automatic";
      }
  }

  std::string
  ModalParameters::name(const EigenSolver choice)
  {
    switch (choice)
      {
        case EigenSolver::krylov_schur:
          return "Krylov-Schur";
        case EigenSolver::lobpcg:
          return "LOBPCG";
        default:
          return "automatic";
      }
  }
} // namespace meshtie
