/**
 * Derived results of a static solution: maximum nodal displacement, strain
 * energy, consistent reaction forces per supported boundary and the global
 * force balance, displacements at probe points, and errors against an exact
 * displacement field when the scene has one.
 */
#ifndef meshtie_output_postprocess_h
#define meshtie_output_postprocess_h

#include <deal.II/base/symmetric_tensor.h>

#include <meshtie/output/stress_report.h>
#include <meshtie/output/verification_parameters.h>
#include <meshtie/scene/transform.h>
#include <meshtie/system/elastic_system.h>

#include <map>

namespace meshtie
{
  struct ReactionForce
  {
    unsigned int body;
    std::string  condition;
    Tensor<1, 3> force;
  };

  struct ProbeValue
  {
    Point<3>     point;
    bool         found = false;
    unsigned int body  = 0;
    Tensor<1, 3> displacement;
    /** The stress there (of the cell with the lowest CellId, where cells meet)
     * and its von Mises value. */
    SymmetricTensor<2, 3> stress;
    double                von_mises = 0;
    /** How far outside the body's cells the point was taken (0 inside,
     * at most point_tolerance of the cell size), or, when not found, from the
     * nearest body @p nearest_body. */
    double       distance     = 0;
    unsigned int nearest_body = 0;
  };

  struct StaticResults
  {
    double       max_displacement = 0;
    unsigned int max_body         = 0;
    Point<3>     max_point;
    double       strain_energy = 0;
    /** Total of body forces and surface loads. */
    Tensor<1, 3>               applied_force;
    std::vector<ReactionForce> reactions;
    /** Sum of the absolute values of all nodal loads (scale of
     * self-equilibrated loads). */
    double load_magnitude = 0;
    /** Largest of |applied force|, load magnitude and |reaction|. */
    double force_scale = 0;
    /** |sum of reactions + applied force| / force_scale. */
    double                  force_balance = 0;
    std::vector<ProbeValue> probes;
    /** Per body: the largest von Mises and the extreme principal stresses
     * (filled by the driver: stress_extremes()). */
    std::vector<BodyStress> body_stress;
    bool                    has_exact = false;
    double l2_error = 0, l2_norm = 0, energy_error = 0, energy_norm = 0;
    /** L2 norms of the stress error and of the exact stress. */
    double stress_error = 0, stress_norm = 0;
    /** Per body: the L2 and energy norms of the error over that body (their
     * squares sum to the squares of l2_error and energy_error). */
    std::vector<double> body_l2_error, body_energy_error;
    /** sqrt(int (lambda + 2 mu) |u|^2) / L: the energy norm of a strain |u|/L.
     */
    double energy_scale = 0;
    /** sqrt(int (lambda + 2 mu)^2 |u|^2) / L: the L2 norm of the stress of a
     * strain |u|/L. */
    double stress_scale = 0;
    /**
     * K u - f of the unconstrained system at the owned tied slave DoFs: the
     * force the interface exerts on the slave body there (before it is
     * passed on to the masters).
     */
    std::map<types::global_dof_index, double> tie_forces;
  };

  /**
   * The norm a relative error is taken against: the field's own @p norm,
   * unless it is round-off next to @p scale, the norm of a strain |u| / L
   * (at most @p noise x @p scale: a strain-free field, a rigid motion), then
   * 1e-3 x @p scale, so that the ratio of two round-off figures is not
   * printed as a figure. Never a floor that grows with a rigid motion over a
   * field that has strain: a stiff body moving rigidly beside a loaded one
   * does not shrink the loaded one's relative error.
   */
  inline double
  relative_error_reference(const double norm,
                           const double scale,
                           const double noise)
  {
    return norm > noise * scale ? norm : std::max(norm, 1e-3 * scale);
  }

  /**
   * Evaluate @p u (one ghosted vector per body) on the system. The reaction
   * of a support is the residual K u - f of the unconstrained system at its
   * constrained components, with the residual of every tied slave DoF passed
   * on to its masters by the weights of @p tie_lines (the lines this rank
   * built), so that the reactions balance the loads. The errors are taken
   * against the exact displacement of @p verification (written in the frame
   * @p frame), the displacements at @p probe_points (scene coordinates).
   * Collective.
   */
  StaticResults
  evaluate_static(
    const ElasticSystem                                           &system,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const std::vector<TieLine>                                    &tie_lines,
    const VerificationParameters                                  &verification,
    const TransformParameters                                     &frame,
    const std::vector<Point<3>> &probe_points);
} // namespace meshtie

#endif
