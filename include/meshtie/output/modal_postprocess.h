/**
 * Mass properties of natural modes: generalized mass int rho |phi|^2,
 * participation factors Gamma_d = int rho phi_d / m_g and effective modal
 * masses (int rho phi_d)^2 / m_g per direction, with the quadrature of the
 * mass matrix (Gauss or Gauss-Lobatto).
 */
#ifndef meshtie_output_modal_postprocess_h
#define meshtie_output_modal_postprocess_h

#include <meshtie/system/elastic_system.h>

namespace meshtie
{
  struct ModeMasses
  {
    double       generalized_mass = 0;
    Tensor<1, 3> participation;
    Tensor<1, 3> effective_mass;
  };

  /** Total mass of the assembly. Collective. */
  double
  total_mass(const ElasticSystem &system);

  /** Mass properties of one mode given per body. Collective. */
  ModeMasses
  mode_masses(
    const ElasticSystem                                           &system,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &phi,
    const bool                                                     lumped);
} // namespace meshtie

#endif
