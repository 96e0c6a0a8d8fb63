/**
 * An estimate of what a body will cost in memory, checked against what the
 * machine has before the mesh is refined, so that a scene that cannot fit is
 * refused with the estimate in the message instead of running out of memory
 * an hour later. Figures measured on this code (summary.json phases): with
 * AMG-CG about 4.9 KB per DoF at p = 1, 11.5 KB at p = 3, 16 KB at p = 4;
 * matrix-free 0.6-1.4 KB; a direct factorization 25-82 KB at p = 1-6 and
 * 1e5 DoFs, growing like DoFs^0.2; plus about 1.5 KB per cell for the mesh.
 */
#ifndef meshtie_scene_memory_estimate_h
#define meshtie_scene_memory_estimate_h

#include <deal.II/base/mpi.h>

#include <meshtie/base/memory_limit.h>

#include <string>

namespace meshtie
{
  /** What a run may use: available bytes (0: unknown), and whether to print the
   * figure. */
  struct MemoryBudget
  {
    double available = 0;
    /** Where 'available' came from (MemoryLimit::source). */
    std::string available_source;
    /** Test mode: say that the memory is exceeded, not by how much the machine
     * has. */
    bool quiet = false;
    /** The static solve will run matrix-free where p >= 2 (Solver/Type). */
    bool matrix_free = false;
    /** ... with AMG on the low-order refined matrix instead of p-multigrid. */
    bool low_order_refined = false;
    /**
     * A modal analysis without matrices ('Inner solver = matrix-free'): the
     * number of modes asked (its vectors dominate), 0 otherwise.
     */
    unsigned int matrix_free_modes = 0;
    /**
     * A modal analysis with 'Inner solver = automatic' and no mixed body: the
     * number of modes asked. Above modal_direct_dof_limit DoFs (all bodies
     * together) the run is matrix-free, and estimated as one.
     */
    unsigned int automatic_modes = 0;
    /**
     * A sparse direct factorization (MUMPS) is made: 'Type = direct' of the
     * static solve or 'Inner solver = direct' of the modes; with 'Inner
     * solver = automatic' up to modal_direct_dof_limit DoFs (automatic_direct).
     */
    bool direct = false;
    /** 'Inner solver = automatic': direct up to modal_direct_dof_limit DoFs. */
    bool automatic_direct = false;
    /** The DoFs of all bodies together, once known (0: this body's alone). */
    double total_dofs = 0;
  };

  /**
   * 'Inner solver = automatic' of a modal analysis factorizes K - sigma M up to
   * this many DoFs and is matrix-free above.
   */
  constexpr double modal_direct_dof_limit = 3e5;

  /** About 3 p^3 DoFs per cell of vector FE_Q(p). */
  inline double
  estimated_dofs(const double cells, const unsigned int degree)
  {
    return 3. * cells * degree * degree * degree;
  }

  /**
   * Whether a run of @p dofs DoFs (all bodies, or one body's before the
   * others are known) makes a direct factorization under @p budget.
   */
  bool
  factorizes(const MemoryBudget &budget, const double dofs);

  /**
   * The advice of a refusal: fewer cells or degrees, an iterative solver
   * where a factorization was the cost, or more memory. @p meshes names what
   * to coarsen.
   */
  std::string
  memory_advice(const MemoryBudget &budget,
                const double        dofs,
                const std::string  &meshes);

  /**
   * Estimated bytes of a static run on @p cells cells of degree @p degree
   * (all ranks), with the assembled matrix or matrix-free (p-multigrid:
   * 0.6-1.4 KB per DoF measured for p = 2..6; with AMG on the low-order
   * refined matrix 4.8 KB).
   */
  double
  estimated_static_bytes(const double        cells,
                         const unsigned int  degree,
                         const MemoryBudget &budget);

  /**
   * The memory available to this run: node_memory_limit() of every node the
   * ranks run on (each node counted once: MemAvailable within the job's
   * cgroup limit and SLURM's grant), summed, and the source of rank 0's
   * node. Collective.
   */
  MemoryLimit
  available_memory(const MPI_Comm comm);


  /**
   * Throw InputError when body @p name with @p cells cells of degree
   * @p degree cannot fit in the budget. Same on every rank.
   */
  void
  require_memory(const std::string  &name,
                 const double        cells,
                 const unsigned int  degree,
                 const MemoryBudget &budget);
} // namespace meshtie

#endif
