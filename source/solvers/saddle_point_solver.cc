#include "saddle_point_solver.h"

#include <deal.II/lac/solver_gmres.h>
#include <deal.II/lac/trilinos_parallel_block_vector.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/system/pressure_blocks.h>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace meshtie
{
  namespace
  {
    using BlockVector = TrilinosWrappers::MPI::BlockVector;

    /** The saddle point [A B^T; B -C] of the mixed formulation. */
    struct SaddlePoint
    {
      const TrilinosWrappers::SparseMatrix &a;
      const PressureBlocks                 &blocks;
      void
      vmult(BlockVector &y, const BlockVector &x) const
      {
        a.vmult(y.block(0), x.block(0));
        blocks.vmult_add_blocks(y.block(0), y.block(1), x.block(0), x.block(1));
      }
    };

    /** diag(AMG of A, S^-1): the norm of the saddle point's residual. */
    struct SaddlePointPreconditioner
    {
      const TrilinosWrappers::PreconditionAMG &amg;
      const PressureBlocks                    &blocks;
      void
      vmult(BlockVector &y, const BlockVector &x) const
      {
        amg.vmult(y.block(0), x.block(0));
        blocks.schur_inverse(y.block(1), x.block(1));
      }
    };

    /** D [A B^T; B -C], D = diag(1, gamma): the pressure equation in units of
     * force. */
    struct ScaledSaddlePoint
    {
      const SaddlePoint &op;
      const double       gamma;
      void
      vmult(BlockVector &y, const BlockVector &x) const
      {
        op.vmult(y, x);
        y.block(1) *= gamma;
      }
    };

    /**
     * [A B^T; 0 -S]^-1 D^-1 (block upper triangular, AMG for A^-1): the
     * right preconditioner of GMRES for the scaled saddle point.
     */
    struct ScaledTriangularPreconditioner
    {
      const TrilinosWrappers::PreconditionAMG &amg;
      const PressureBlocks                    &blocks;
      const double                             gamma;
      mutable TrilinosWrappers::MPI::Vector    t, xp;
      void
      vmult(BlockVector &y, const BlockVector &x) const
      {
        xp = x.block(1);
        xp *= -1. / gamma;
        blocks.schur_inverse(y.block(1), xp);
        t = x.block(0);
        blocks.subtract_transpose(t, y.block(1));
        amg.vmult(y.block(0), t);
      }
    };

  } // namespace

  void
  solve_saddle_point(const ElasticSystem                     &system,
                     const SolverParameters                  &prm,
                     const TrilinosWrappers::PreconditionAMG &amg,
                     const TrilinosWrappers::MPI::Vector     &f,
                     TrilinosWrappers::MPI::Vector           &solution,
                     TrilinosWrappers::MPI::Vector           &residual,
                     SolveStatistics                         &stats,
                     const std::function<bool(double)>       &good_enough)
  {
    const PressureBlocks           &blocks = *system.pressure;
    const SaddlePoint               op{system.matrix, blocks};
    const SaddlePointPreconditioner preconditioner{amg, blocks};
    const std::vector<IndexSet> partitioning = {system.dof_map.locally_owned,
                                                blocks.owned};
    BlockVector                 x(partitioning, system.comm), b(x), r(x), z(x);
    // mean diagonal of A over the mean diagonal of S: force / (length^3)
    // squared, so that gamma (B u - C p) is a force
    double a_diagonal = 0;
    for (const auto i : system.dof_map.locally_owned)
      a_diagonal += std::abs(system.matrix.diag_element(i));
    a_diagonal =
      Utilities::MPI::sum(a_diagonal, system.comm) / system.dof_map.n_dofs();
    const double gamma = std::sqrt(a_diagonal / blocks.mean_schur_diagonal());
    b.block(0)         = f;
    preconditioner.vmult(z, b);
    const double b_norm        = std::sqrt(z * b);
    const auto   true_residual = [&]() {
      op.vmult(r, x);
      r.sadd(-1., 1., b);
      preconditioner.vmult(z, r);
      return std::sqrt(std::max(0., z * r)) / b_norm;
    };
    for (unsigned int restart = 0; restart <= 6; ++restart)
      {
        const unsigned int left = prm.max_iterations > stats.iterations ?
                                    prm.max_iterations - stats.iterations :
                                    0;
        // (GMRES measures the Euclidean residual of (f - A u - B^T p,
        // gamma (B u - C p)), gamma in units that make both forces; the
        // true residual decides)
        const double     current = restart == 0 ? 1. : stats.relative_residual;
        ReductionControl control(std::max(left, 1u),
                                 0.,
                                 std::min(0.5, 0.3 * prm.tolerance / current),
                                 false,
                                 false);
        try
          {
            SolverGMRES<BlockVector>::AdditionalData data(100, true);
            SolverGMRES<BlockVector>                 gmres(control, data);
            gmres.solve(
              ScaledSaddlePoint{op, gamma},
              x,
              b,
              ScaledTriangularPreconditioner{amg, blocks, gamma, {}, {}});
          }
        catch (const SolverControl::NoConvergence &e)
          {
            std::ostringstream o;
            o << "the static solve did not converge: GMRES stopped at 'Maximum iterations' = "
              << prm.max_iterations << " having reduced its residual by "
              << std::setprecision(2)
              << e.last_residual / control.initial_value() << " (asked for "
              << control.reduction()
              << "). Raise 'Maximum iterations' in subsection Solver, loosen 'Tolerance', or "
                 "use 'Type = direct' for a small problem. A stagnating residual often "
                 "means a body is not fully supported.";
            throw ComputationError(o.str());
          }
        stats.iterations += control.last_step();
        const double previous   = stats.relative_residual;
        stats.relative_residual = true_residual();
        solution                = x.block(0);
        residual                = r.block(0);
        if (good_enough(0.1) ||
            (restart > 0 && !(stats.relative_residual < 0.5 * previous)))
          break;
        ++stats.refinement_steps;
      }
  }

} // namespace meshtie
