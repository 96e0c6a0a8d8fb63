#include <meshtie/base/exceptions.h>
#include <meshtie/scene/material_parameters.h>

#include <cmath>
#include <iomanip>
#include <sstream>

namespace meshtie
{
  // ------------------------------------------------------------ Material
  void
  MaterialParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.declare_entry("Young's modulus",
                      "-1",
                      Patterns::Double(),
                      "Young's modulus E of the material, in units of stress "
                      "consistent with lengths and loads (for example Pa with "
                      "m and N, or MPa with mm and N). Required: must be "
                      "positive.");
    prm.declare_entry("Poisson's ratio",
                      "0.3",
                      Patterns::Double(-1, 0.5),
                      "Poisson's ratio nu, dimensionless, -1 < nu < 0.5. "
                      "Values close to 0.5 (nearly incompressible) make the "
                      "displacement formulation lock at low order and its "
                      "stiffness matrix ill-conditioned: see 'Formulation'.");
    prm.declare_entry("Density",
                      "0",
                      Patterns::Double(0),
                      "Mass density, in mass per volume of the consistent "
                      "unit system. Multiplies the gravity acceleration of "
                      "subsection Loads.");
    prm.declare_entry(
      "Formulation",
      "automatic",
      Patterns::Selection("automatic|displacement|mixed"),
      "'displacement': the displacement-only formulation. 'mixed': "
      "the mixed u-p formulation, with the dilatation of every cell "
      "projected on polynomials of degree p - 1 (discontinuous "
      "pressure): free of volumetric locking as nu approaches 0.5. "
      "The direct solver and the modal analysis eliminate the "
      "pressure cell by cell; AMG-CG becomes GMRES on the saddle "
      "point (block triangular: ML on the shear part, the pressure "
      "mass for the Schur complement), whose iterations do not "
      "grow with lambda / mu. "
      "Not available with 'Type = matrix-free'. 'automatic': mixed "
      "for nu > 0.49, displacement otherwise.");
  }

  void
  MaterialParameters::parse_parameters(ParameterHandler &prm)
  {
    youngs_modulus      = prm.get_double("Young's modulus");
    poissons_ratio      = prm.get_double("Poisson's ratio");
    density             = prm.get_double("Density");
    const std::string f = prm.get("Formulation");
    formulation         = f == "mixed"        ? Formulation::mixed :
                          f == "displacement" ? Formulation::displacement :
                                                Formulation::automatic;
  }

  void
  MaterialParameters::check() const
  {
    MESHTIE_REQUIRE(youngs_modulus > 0,
                    "Material '" + name + "': 'Young's modulus' is " +
                      (youngs_modulus == -1 ? std::string("not set") :
                                              std::to_string(youngs_modulus)) +
                      ", expected a positive number. Set it in subsection "
                      "'Material " +
                      name + "'.");
    MESHTIE_REQUIRE(poissons_ratio < 0.5 && poissons_ratio > -1,
                    "Material '" + name + "': 'Poisson's ratio' is " +
                      std::to_string(poissons_ratio) +
                      ", expected -1 < nu < 0.5 (0.5 is incompressible, "
                      "which a displacement formulation cannot represent).");
    // lambda / mu = 2 nu / (1 - 2 nu): beyond 1e10 the stiffness (and in the
    // mixed formulation the pressure's 1 / lambda against the shear) keeps
    // fewer than 6 digits in double precision (epsilon lambda / mu > 2e-6)
    std::ostringstream nu;
    nu << std::setprecision(15) << poissons_ratio;
    MESHTIE_REQUIRE(
      0.5 - poissons_ratio >= 1e-10,
      "Material '" + name + "': 'Poisson's ratio' is " + nu.str() +
        ", within 1e-10 of 0.5: lambda / mu is then above 1e10, and in double "
        "precision the solution keeps fewer than 6 digits (the reactions would "
        "not balance the loads). Use nu <= 0.4999999999: with the mixed u-p "
        "formulation (automatic above 0.49) the answer then differs from the "
        "incompressible one by about 1e-9.");
  }

  double
  MaterialParameters::lambda() const
  {
    return youngs_modulus * poissons_ratio /
           ((1 + poissons_ratio) * (1 - 2 * poissons_ratio));
  }

  double
  MaterialParameters::mu() const
  {
    return youngs_modulus / (2 * (1 + poissons_ratio));
  }

  bool
  MaterialParameters::mixed() const
  {
    return formulation == Formulation::mixed ||
           (formulation == Formulation::automatic && poissons_ratio > 0.49);
  }
} // namespace meshtie
