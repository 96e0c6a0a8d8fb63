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
    prm.leave_subsection();
  }

  void
  ErrorEstimateParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Error estimate");
    const std::string m = prm.get("Method");
    method = m == "none" ? Method::none : m == "p-hierarchical" ? Method::p_hierarchical : Method::automatic;
    prm.leave_subsection();
  }
} // namespace meshtie
