/**
 * The sparsity of assembled matrices in whole nodes. ML's AMG treats the three
 * displacement components of a support point as one node (PDE equations = 3;
 * the DoFs are numbered support point by support point, components in order,
 * so DoFs 3n, 3n + 1, 3n + 2 are one node). A constraint that couples
 * components (a tie across a gap: the slave's y row holds the master's x
 * DoFs through the rotation of the gap vector) gives a row the x column of a
 * node without its y and z. Where such a node is a ghost of a rank, ML's
 * MIS aggregation (which it switches to when a rank holds few rows, on 16
 * ranks of a 4000-row coarse level) finds a "deficient ghost block" and ends
 * the process. The patterns below hold whole nodes: the missing entries are
 * structural zeros, which change no value and no aggregate.
 */
#ifndef meshtie_system_node_blocks_h
#define meshtie_system_node_blocks_h

#include <deal.II/base/types.h>

#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/trilinos_sparsity_pattern.h>

#include <vector>

namespace meshtie
{
  using namespace dealii;

  /** Sorts @p indices and completes them to whole nodes (no duplicates). */
  void
  complete_node_blocks(std::vector<types::global_dof_index> &indices);

  /**
   * What constraints.add_entries_local_to_global(@p indices, @p sp, false)
   * adds for one cell (the coupling of its unconstrained DoFs and of the
   * masters of its constrained ones; a constrained DoF's diagonal), with the
   * coupled DoFs completed to whole nodes. @p work is reused storage.
   */
  void
  add_condensed_entries_by_node(
    const AffineConstraints<double>            &constraints,
    const std::vector<types::global_dof_index> &indices,
    TrilinosWrappers::SparsityPattern          &sp,
    std::vector<types::global_dof_index>       &work);
} // namespace meshtie

#endif
