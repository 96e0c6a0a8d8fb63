/**
 * One constraint line of a tie, u_row = sum_j weight_j u_j, as the system
 * puts it into its one AffineConstraints object (ties/ builds them).
 */
#ifndef meshtie_ties_tie_line_h
#define meshtie_ties_tie_line_h

#include <deal.II/base/types.h>

#include <utility>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  struct TieLine
  {
    types::global_dof_index                                 row;
    std::vector<std::pair<types::global_dof_index, double>> entries;
    /**
     * The share of the interface this DoF stands for: D_i, the integral of
     * the slave shape function times its dual function over the tied slave
     * surface (mortar ties); 0 where the rule does not compute it
     * (node-to-face). The interface traction is the slave residual / D_i.
     */
    double area = 0;
  };
} // namespace meshtie

#endif
