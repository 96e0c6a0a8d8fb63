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
      "mode squared, up to a higher-order term). It costs the enriched problem's "
      "set-up and solve ('Modal solve at p + 1'): on the shipped CubeSat 25 s "
      "after a 7 s modal run with the direct inner solver, 67 s after 75 s "
      "matrix-free.");
    prm.declare_entry(
      "Modal solve at p + 1",
      "subspace iteration",
      Patterns::Selection("subspace iteration|eigen-solver"),
      "How the modal estimate solves the eigen-problem at p + 1. 'subspace "
      "iteration': from the modes at p (and the few more the eigen-solver "
      "converged), interpolated: each step one solve of K - sigma M per mode "
      "(inverse iteration in correction form) and Rayleigh-Ritz, until no "
      "asked frequency moves by more than 1 % of its change from the start "
      "(at most 10 steps; the Ritz values bound the enriched eigenvalues from "
      "above). 'eigen-solver': the whole eigen-solve again from a random start, "
      "as the analysis itself (Krylov-Schur or LOBPCG), which costs more: on the "
      "shipped CubeSat (97704 DoFs at p + 1, the same estimates to 4 digits) 25 "
      "against 30 s with the direct inner solver, whose factorization dominates, "
      "and 67 against 193 s matrix-free.");
    prm.leave_subsection();
  }

  void
  ErrorEstimateParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Error estimate");
    const std::string m = prm.get("Method");
    method              = m == "none"           ? Method::none :
                          m == "p-hierarchical" ? Method::p_hierarchical :
                                                  Method::automatic;
    modes               = prm.get_bool("Modes");
    modes_by_subspace_iteration =
      prm.get("Modal solve at p + 1") == "subspace iteration";
    prm.leave_subsection();
  }
} // namespace meshtie
