#include <meshtie/ties/tie_rule.h>

namespace meshtie
{
  std::array<TieLine, 3>
  NodeToFaceRule::lines(
    const std::array<types::global_dof_index, 3> &slave_dofs,
    const Point<3>                               &x_s,
    const MasterFace                             &face,
    const Projection                             &proj) const
  {
    const unsigned int     ns = proj.values.size();
    const Tensor<1, 3>     r  = x_s - proj.point;
    std::array<TieLine, 3> result;
    for (unsigned int c = 0; c < 3; ++c)
      {
        TieLine &line = result[c];
        line.row      = slave_dofs[c];
        for (unsigned int k = 0; k < ns; ++k)
          for (unsigned int e = 0; e < 3; ++e)
            {
              // coefficient of u_{k,e} in u_s,c:
              //   delta_ce (phi_k + 1/2 grad phi_k . r) - 1/2 d_c phi_k r_e
              double w = (c == e ? proj.values[k] : 0.);
              if (rigid_correction)
                w += 0.5 * ((c == e ? proj.gradients[k] * r : 0.) -
                            proj.gradients[k][c] * r[e]);
              if (std::abs(w) > 1e-14)
                line.entries.emplace_back(face.dofs[e * ns + k], w);
            }
      }
    return result;
  }
} // namespace meshtie
