/**
 * The low-order refined (LOR) stiffness matrix of the assembly: every cell of
 * degree p is cut into p^3 sub-cells between its Gauss-Lobatto nodes, and a
 * trilinear elasticity element on each sub-cell (its corners are the nodes'
 * positions on the body's mapped geometry) couples the same DoFs as the
 * high-order matrix. The FE_Q(p) matrix on GLL nodes and this matrix are
 * spectrally equivalent with constants that do not depend on p (Canuto,
 * Orszag; Deville and Mund), so AMG built on it preconditions the high-order
 * system with iteration counts that do not grow with p, for a fraction of the
 * set-up cost and memory of AMG on the high-order matrix. The same
 * AffineConstraints (ties and Dirichlet conditions) are eliminated from it.
 */
#ifndef meshtie_system_low_order_refined_h
#define meshtie_system_low_order_refined_h

#include <meshtie/system/elastic_system.h>

namespace meshtie
{
  /**
   * Build the sparsity pattern of the LOR matrix of @p system and assemble
   * it (the constraints of the system eliminated, unit diagonal on
   * constrained rows as in the stiffness matrix) into @p lor.
   */
  void
  assemble_low_order_refined(const ElasticSystem            &system,
                             TrilinosWrappers::SparseMatrix &lor);
} // namespace meshtie

#endif
