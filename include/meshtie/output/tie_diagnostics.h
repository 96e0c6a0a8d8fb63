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

#include <limits>

namespace meshtie
{
  struct TieJumps
  {
    double max_node_jump = 0;
    /** Plain |u_s - u_m(x_p)| at the slave nodes (differs from 0 across gaps).
     */
    double             max_node_jump_plain = 0;
    double             max_between_jump    = 0;
    double             max_traction_jump   = 0;
    double             rms_traction_jump   = 0;
    double             max_traction        = 0;
    unsigned long long n_points            = 0;
  };

  /** One entry per pair of @p ties. @p ghosted holds all master DoFs.
   * Collective. */
  std::vector<TieJumps>
  evaluate_tie_jumps(
    const ElasticSystem                                           &system,
    const Ties                                                    &ties,
    const TrilinosWrappers::MPI::Vector                           &ghosted,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const bool rigid_correction);

  /**
   * The interface traction at the tied slave nodes: lambda_i = r_i / D_i,
   * with r_i = (K u - f)_i the force the interface exerts on the slave body
   * at node i and D_i the node's share of the tied surface (the mortar D_i;
   * for node-to-face ties the integral of the slave shape function over the
   * slave faces whose nodes are all tied). With dual mortar ties it is the
   * discrete Lagrange multiplier of the tie, a consistent traction; it is
   * compared with the tractions sigma n computed from the stresses on the
   * slave side (nodal average over the slave cells) and on the master side
   * (at the projection), n the outward slave normal (the reversed master
   * normal at the projection).
   */
  struct InterfaceTraction
  {
    struct Node
    {
      /** Index into Ties::nodes (this rank's). */
      unsigned int index = 0;
      unsigned int pair  = 0;
      double       area  = 0;
      Tensor<1, 3> lambda, slave, master, normal;
      /** On the rim of the joint: a slave boundary face around it is not tied.
       */
      bool rim = false;
    };
    struct Pair
    {
      /** Sum of r_i over every tied component of the slave nodes (a component
       * held by a support is left out, the node's other components counted):
       * the force the master exerts on the slave. */
      Tensor<1, 3> force;
      double       max_lambda = 0;
      /** |lambda - sigma_s n| and |lambda - sigma_m n| over the nodes: max and
       * rms. */
      double max_slave_misfit = 0, rms_slave_misfit = 0;
      double max_master_misfit = 0, rms_master_misfit = 0;
      /** Largest compressive and tensile normal traction lambda . n. */
      double             min_normal = std::numeric_limits<double>::max();
      double             max_normal = -std::numeric_limits<double>::max();
      double             max_shear  = 0;
      unsigned long long n_nodes    = 0;
      /** Where the largest misfits are (the slave node; all ranks), and
       * whether that node is on the rim of the joint. */
      Point<3> max_slave_misfit_at, max_master_misfit_at;
      bool max_slave_misfit_on_rim = false, max_master_misfit_on_rim = false;
    };
    /** The owned tied slave nodes whose three DoFs are tie lines. */
    std::vector<Node> nodes;
    /** One per pair of the ties (all ranks). */
    std::vector<Pair> pairs;
  };

  /** @p tie_forces: StaticResults::tie_forces. Collective. */
  InterfaceTraction
  evaluate_interface_traction(
    const ElasticSystem                                           &system,
    const Ties                                                    &ties,
    const TrilinosWrappers::MPI::Vector                           &ghosted,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const std::map<types::global_dof_index, double>               &tie_forces);

  /** The DoFs a rank must see to evaluate the jumps: all master-surface DoFs.
   */
  IndexSet
  tie_evaluation_dofs(const ElasticSystem &system, const Ties &ties);
} // namespace meshtie

#endif
