/**
 * Subsection `Material <name>` of a parameter file: an isotropic linear
 * elastic material and the formulation (displacement or mixed u-p) its
 * bodies are discretized with.
 */
#ifndef meshtie_scene_material_parameters_h
#define meshtie_scene_material_parameters_h

#include <deal.II/base/parameter_handler.h>

#include <string>

namespace meshtie
{
  using namespace dealii;

  /** Subsection `Material <name>`: isotropic linear elastic material. */
  struct MaterialParameters
  {
    std::string name;
    /** `Young's modulus`, in units of stress (consistent units). */
    double youngs_modulus = 0;
    /** `Poisson's ratio`, dimensionless, in (-1, 0.5). */
    double poissons_ratio = 0;
    /** `Density`, mass per volume; used by gravity loads. */
    double density = 0;
    /**
     * `Formulation`: the pure displacement formulation, or the mixed u-p one
     * (the dilatation of every cell projected on P_{p-1}, discontinuous:
     * free of volumetric locking, and solved as a saddle point by the
     * iterative solver); automatic: mixed for nu > 0.49.
     */
    enum class Formulation
    {
      automatic,
      displacement,
      mixed
    };
    Formulation formulation = Formulation::automatic;

    static void
    declare_parameters(ParameterHandler &prm);
    void
    parse_parameters(ParameterHandler &prm);
    void
    check() const;

    /** Lame's first parameter. */
    double
    lambda() const;
    /** Shear modulus. */
    double
    mu() const;
    /** Whether the mixed u-p formulation is used ('Formulation', automatic: nu
     * > 0.49). */
    bool
    mixed() const;
  };
} // namespace meshtie

#endif
