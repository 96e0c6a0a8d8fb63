#include <deal.II/base/mpi.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/base/memory_limit.h>
#include <meshtie/scene/memory_estimate.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

namespace meshtie
{
  using namespace dealii;

  bool
  factorizes(const MemoryBudget &budget, const double dofs)
  {
    return budget.direct ||
           (budget.automatic_direct && dofs <= modal_direct_dof_limit);
  }

  std::string
  memory_advice(const MemoryBudget &budget,
                const double        dofs,
                const std::string  &meshes)
  {
    return "Use " + meshes + ", " +
           (factorizes(budget, dofs) ?
              "an iterative solver (subsection Solver, 'Type = automatic'; subsection "
              "'Modal analysis', 'Inner solver = matrix-free'), " :
              "") +
           (budget.available_source.find("SLURM") != std::string::npos ||
                budget.available_source.find("cgroup") != std::string::npos ?
              "or more memory (ask the scheduler for more: sbatch --mem or "
              "--mem-per-cpu, or more nodes)." :
              "or more memory (more nodes).");
  }

  namespace
  {
    /** The DoFs the choices depend on: all bodies' once known, else this
     * body's. */
    double
    dofs_of(const double        cells,
            const unsigned int  degree,
            const MemoryBudget &budget)
    {
      return budget.total_dofs > 0 ? budget.total_dofs :
                                     estimated_dofs(cells, degree);
    }

    /** The modes of a matrix-free modal analysis (explicit, or automatic above
     * the limit). */
    unsigned int
    matrix_free_modes(const double        cells,
                      const unsigned int  degree,
                      const MemoryBudget &budget)
    {
      if (budget.matrix_free_modes > 0)
        return budget.matrix_free_modes;
      return budget.automatic_modes > 0 &&
                 dofs_of(cells, degree, budget) > modal_direct_dof_limit ?
               budget.automatic_modes :
               0;
    }

    /** Bytes per DoF of a body and which estimate gave them (for the message).
     */
    struct PerDoF
    {
      double      bytes;
      const char *label;
    };

    PerDoF
    per_dof_bytes(const double        cells,
                  const unsigned int  degree,
                  const MemoryBudget &budget)
    {
      // matrix, AMG hierarchy and vectors about (3 + 2.8 p) KB per DoF
      // (measured 4.9 / 11.5 / 16 KB at p = 1 / 3 / 4); matrix-free with
      // AMG on the low-order refined matrix 4.8 KB at p = 2, 4 and 6; with
      // p-multigrid 1.4 / 1.05 / 0.99 / 1.08 KB at p = 2 / 3 / 4 / 6 and 3.5e5
      // DoFs, 0.64 KB at p = 4 and 1e6 DoFs (whole process)
      // matrix-free modes: LOBPCG holds about 12 vectors per block column,
      // the block 4/3 of the modes (measured 4.1 KB per DoF for 20 modes,
      // p = 3, 1.1e6 DoFs, whole process)
      // a MUMPS factorization: denser with p, and its factors grow faster
      // than the DoFs (nested dissection). Measured (static, clamped cube,
      // whole process) 25 / 28 / 35 / 43 / 82 KB per DoF at p = 1 / 2 / 3 /
      // 4 / 6 and 1e5 DoFs; modes 38 KB at 1.3e5 and 49 KB at 4.3e5 DoFs
      const double dofs = dofs_of(cells, degree, budget);
      const double p    = degree;
      const PerDoF factorization{(26000. + 1600. * p * p) *
                                   std::pow(std::max(dofs, 1e4) / 1e5, 0.2),
                                 " with a direct factorization"};
      // without a factorization; automatic modes taken matrix-free if @p
      // above_limit
      const auto iterative = [&](const bool above_limit) -> PerDoF {
        const unsigned int modes = budget.matrix_free_modes > 0 ?
                                     budget.matrix_free_modes :
                                   above_limit ? budget.automatic_modes :
                                                 0;
        if (modes > 0)
          return {1500. + 8. * 12. * (4. / 3.) * (modes + 4),
                  " matrix-free modes"};
        if (budget.matrix_free && degree >= 2)
          return {budget.low_order_refined ? 5000. : 1500., " matrix-free"};
        return {3000. + 2800. * degree, ""};
      };
      // 'Inner solver = automatic' chooses by the DoFs of all bodies: while a
      // body is checked alone (total unknown), the other bodies may take the
      // total above the limit, so the cheaper of the two choices is checked
      // here and the right one with the total
      if (!budget.direct && budget.automatic_direct && budget.total_dofs == 0 &&
          dofs <= modal_direct_dof_limit)
        {
          const PerDoF other = iterative(true);
          return other.bytes < factorization.bytes ? other : factorization;
        }
      if (factorizes(budget, dofs))
        return factorization;
      return iterative(matrix_free_modes(cells, degree, budget) > 0);
    }
  } // namespace

  double
  estimated_static_bytes(const double        cells,
                         const unsigned int  degree,
                         const MemoryBudget &budget)
  {
    // the mesh about 1.5 KB per cell
    return 1500. * cells + estimated_dofs(cells, degree) *
                             per_dof_bytes(cells, degree, budget).bytes;
  }

  MemoryLimit
  available_memory(const MPI_Comm comm)
  {
    MPI_Comm node;
    MPI_Comm_split_type(comm, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node);
    const bool leader = Utilities::MPI::this_mpi_process(node) == 0;
    // what this run's ranks on the node hold already (libraries, MPI)
    const double used = Utilities::MPI::sum(resident_bytes(), node);
    MPI_Comm_free(&node);
    const MemoryLimit  here  = leader ? node_memory_limit(used) : MemoryLimit();
    const unsigned int nodes = Utilities::MPI::sum(leader ? 1u : 0u, comm);
    MemoryLimit        all;
    all.bytes = Utilities::MPI::sum(here.bytes, comm);
    // rank 0 leads its node: its source names the limit (on one node, all)
    all.source = Utilities::MPI::broadcast(comm, here.source, 0);
    if (nodes > 1)
      all.source += " on the first of " + std::to_string(nodes) +
                    " nodes, summed over them";
    return all;
  }

  void
  require_memory(const std::string  &name,
                 const double        cells,
                 const unsigned int  degree,
                 const MemoryBudget &budget)
  {
    const double available = budget.available;
    const double need      = estimated_static_bytes(cells, degree, budget);
    if (available > 0 && need > available)
      {
        std::ostringstream o;
        o << "Body '" << name << "': " << num(cells, 3) << " cells of degree "
          << degree << " need about " << num(need / 1e9, 3)
          << " GB (an estimate: about 3 p^3 DoFs per cell, "
          << num(per_dof_bytes(cells, degree, budget).bytes / 1000., 2)
          << " KB per DoF" << per_dof_bytes(cells, degree, budget).label
          << "), more than the ranks of this run have";
        if (!budget.quiet)
          o << " (" << num(available / 1e9, 3)
            << " GB available: " << budget.available_source << ")";
        o << ". "
          << memory_advice(
               budget,
               dofs_of(cells, degree, budget),
               "fewer 'Global refinements' or 'Subdivisions', a lower "
               "'Polynomial degree'");
        throw InputError(o.str());
      }
  }
} // namespace meshtie
