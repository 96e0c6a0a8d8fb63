/**
 * How well the ties hold after the solve, per tied body pair: the
 * displacement jump at the slave nodes (the constraint residual, zero up to
 * round-off; with gaps it is measured after the rigid rotation of the offset
 * vector), the jump between the slave nodes (at Gauss points of slave faces
 * whose nodes are all tied, where node-to-face ties are not conforming), and
 * the traction jump t_s - sigma_m(x_p) n_s there, relative to the largest
 * slave traction.
 */
#ifndef meshtie_output_tie_diagnostics_h
#define meshtie_output_tie_diagnostics_h

#include <meshtie/system/elastic_system.h>
#include <meshtie/ties/ties.h>

namespace meshtie
{
  struct TieJumps
  {
    double max_node_jump = 0;
    /** Plain |u_s - u_m(x_p)| at the slave nodes (differs from 0 across gaps). */
    double max_node_jump_plain = 0;
    double max_between_jump    = 0;
    double max_traction_jump   = 0;
    double rms_traction_jump   = 0;
    double max_traction        = 0;
    unsigned long long n_points = 0;
  };

  /** One entry per pair of @p ties. @p ghosted holds all master DoFs. Collective. */
  std::vector<TieJumps>
  evaluate_tie_jumps(const ElasticSystem &                                           system,
                     const Ties &                                                    ties,
                     const TrilinosWrappers::MPI::Vector &                           ghosted,
                     const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
                     const bool rigid_correction);

  /** The DoFs a rank must see to evaluate the jumps: all master-surface DoFs. */
  IndexSet tie_evaluation_dofs(const ElasticSystem &system, const Ties &ties);
} // namespace meshtie

#endif
