/**
 * The reactions of a static solution (private to output/; used by
 * evaluate_static in postprocess.cc): the residual r = K u - f of the
 * unconstrained system, the forces of constrained DoFs passed on along their
 * constraints (hanging nodes, ties, supports with entries), and per
 * prescribed-displacement condition the force it takes.
 */
#ifndef meshtie_output_reactions_h
#define meshtie_output_reactions_h

#include <deal.II/base/types.h>

#include <deal.II/lac/la_parallel_vector.h>

#include <meshtie/output/postprocess.h>
#include <meshtie/system/elastic_system.h>

#include <map>
#include <utility>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  /** The loads of body @p b into @p res (applied force, load magnitude), and
   * the residual K u - f at the DoFs of its cells that touch a support or a
   * tie into @p residual (not yet compressed). */
  void
  add_loads_and_residual(const ElasticSystem &system,
                         unsigned int         b,
                         const LinearAlgebra::distributed::Vector<double> &u_b,
                         StaticResults                                    &res,
                         LinearAlgebra::distributed::Vector<double> &residual);

  /** The multipliers of the supports' lines with entries (u . n = 0), and
   * those lines. */
  struct ConstraintForces
  {
    std::map<types::global_dof_index, double> lambda_of;
    std::map<types::global_dof_index,
             std::vector<std::pair<types::global_dof_index, double>>>
      support_lines;
  };

  /**
   * The force a constrained DoF receives passed to its masters with the
   * weights of its constraint, round by round (chains of ties), so that a
   * support's reaction includes what the ties carry into it: first a hanging
   * node on a tied face to its coarse face's DoFs, then the ties' slaves
   * (their forces kept in res.tie_forces), hanging nodes and the supports'
   * lines with entries (their multipliers kept).
   */
  ConstraintForces
  pass_constraint_forces(const ElasticSystem                        &system,
                         const std::vector<TieLine>                 &tie_lines,
                         LinearAlgebra::distributed::Vector<double> &residual,
                         StaticResults                              &res);

  /**
   * Per body and prescribed-displacement condition, the residual summed over
   * its constrained DoFs (this rank's share), into res.reactions. A DoF that
   * several supports share counts once, for the support that holds it: the
   * prescribed displacements in the order of their boundary ids, then the
   * normal-displacement faces, whose nodes give their whole residual.
   */
  void
  collect_reactions(const ElasticSystem                              &system,
                    const LinearAlgebra::distributed::Vector<double> &residual,
                    ConstraintForces                                 &forces,
                    StaticResults                                    &res);
} // namespace meshtie

#endif
