#include <meshtie/output/error_estimate_parameters.h>

namespace meshtie
{
  void
  ErrorEstimateParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Error estimate");
    prm.declare_entry(
      "Method",
      "automatic",
      Patterns::Selection("automatic|p-hierarchical|none"),
      "How a static analysis estimates its discretisation error where no exact "
      "answer is known. 'p-hierarchical': the scene is solved again with every "
      "body's order raised by one on the same meshes, and the difference (in the "
      "energy norm per cell, body and assembly, and of the strain energy, the "
      "largest displacement, the probes and the reactions) is the estimate; it "
      "costs that second solve (about 2-4 x the first), and is reported with its "
      "cost. Where an exact answer is given (subsection Verification) the "
      "effectivity (estimate / true error) is printed too. 'automatic': "
      "p-hierarchical unless a body has p = 8 (the highest order) or the second "
      "solve does not fit in memory, which the run then says. 'none': no estimate.");
    prm.declare_entry(
      "Modes",
      "true",
      Patterns::Bool(),
      "Whether a modal analysis estimates the error of its frequencies and mode "
      "shapes too (with 'Method' not 'none'): the eigen-problem solved again with "
      "every order raised by one on the same meshes; the estimate of the i-th "
      "frequency is its difference from the enriched i-th frequency, that of the "
      "i-th mode shape in the energy norm sqrt(|lambda_i - lambda_i+|/lambda_i+) "
      "(the eigenvalue error of a Galerkin approximation is the energy error of its "
      "mode squared, up to a higher-order term). It costs that second eigen-solve, "
      "typically 2-4 x the first.");
    prm.leave_subsection();
  }

  void
  ErrorEstimateParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Error estimate");
    const std::string m = prm.get("Method");
    method = m == "none" ? Method::none : m == "p-hierarchical" ? Method::p_hierarchical : Method::automatic;
    modes  = prm.get_bool("Modes");
    prm.leave_subsection();
  }
} // namespace meshtie
