/**
 * The rule that turns a slave node and its projection on a master face into
 * constraint weights: the single replaceable piece of the ties. The
 * node-to-face rule of Kukushkin et al. 2019 (eq. 8) is u_s = sum_j N_j(xi) u_j
 * per component; with the rigid-body correction the master's infinitesimal
 * rotation at the projected point is added times the offset,
 * u_s = u_m(x_p) + W_m(x_p) (x_s - x_p), W_m = skew(grad u_m), which keeps all
 * six rigid motions exact across gaps and overlaps (see shared/NOTES.md).
 */
#ifndef meshtie_ties_tie_rule_h
#define meshtie_ties_tie_rule_h

#include <meshtie/ties/master_surface.h>
#include <meshtie/ties/tie_line.h>

#include <array>

namespace meshtie
{
  class NodeToFaceRule
  {
  public:
    explicit NodeToFaceRule(const bool rigid_correction)
      : rigid_correction(rigid_correction)
    {}

    /**
     * Weights for the three components of the slave node at @p x_s (global
     * DoFs @p slave_dofs), projected to @p proj on face @p face.
     */
    std::array<TieLine, 3>
    lines(const std::array<types::global_dof_index, 3> &slave_dofs,
          const Point<3>                               &x_s,
          const MasterFace                             &face,
          const Projection                             &proj) const;

  private:
    const bool rigid_correction;
  };
} // namespace meshtie

#endif
