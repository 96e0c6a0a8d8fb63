#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/expressions.h>
#include <meshtie/base/format.h>
#include <meshtie/output/verification_parameters.h>

#include <algorithm>
#include <cmath>

namespace meshtie
{
  // ------------------------------------------------------------ Verification
  void
  VerificationParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Verification");
    prm.declare_entry("Exact displacement",
                      "",
                      Patterns::Anything(),
                      "The exact displacement field if it is known (patch "
                      "tests, manufactured solutions): three expressions in "
                      "x, y, z separated by semicolons. The run then reports "
                      "relative L2, energy-norm and stress errors. Empty: no "
                      "exact answer.");
    prm.declare_entry(
      "Frame",
      "",
      Patterns::Anything(),
      "Empty: 'Exact displacement', the 'Probe points' of subsection "
      "Output and 'Reference probe displacements' are in scene "
      "coordinates. A body's name: they are written in the frame of "
      "that body's mesh as generated or read, before its Transform; "
      "meshtie moves the points and turns (and scales) the vectors "
      "with that Transform, so one exact answer serves a scene "
      "wherever it sits.");
    prm.declare_entry(
      "Maximum relative stress error",
      "0",
      Patterns::Double(0),
      "If positive, the run fails when the relative L2 error of the "
      "stress (against the exact displacement's gradient) of the "
      "last cycle exceeds it.");
    prm.declare_entry("Maximum relative L2 error",
                      "0",
                      Patterns::Double(0),
                      "If positive, the run fails (non-zero exit) when the "
                      "relative L2 displacement error of the last cycle "
                      "exceeds it.");
    prm.declare_entry("Maximum relative energy error",
                      "0",
                      Patterns::Double(0),
                      "If positive, the run fails when the relative "
                      "energy-norm error of the last cycle exceeds it.");
    prm.declare_entry("Refinement cycles",
                      "1",
                      Patterns::Integer(1, 8),
                      "Solve the scene this many times, each time with one "
                      "more global refinement of every body, and print a "
                      "convergence table (errors and rates).");
    prm.declare_entry("Expected L2 rate",
                      "0",
                      Patterns::Double(0),
                      "If positive, the run fails when an observed L2 "
                      "convergence rate between the last two cycles is "
                      "further than 'Rate tolerance' from it.");
    prm.declare_entry("Expected energy rate",
                      "0",
                      Patterns::Double(0),
                      "As 'Expected L2 rate', for the energy norm.");
    prm.declare_entry("Rate tolerance",
                      "0.2",
                      Patterns::Double(0),
                      "Accepted deviation of the observed from the expected "
                      "rates.");
    prm.declare_entry("Reference probe displacements",
                      "",
                      Patterns::Anything(),
                      "Known displacements at the 'Probe points' of subsection "
                      "Output (for example from beam theory), one vector of "
                      "three comma-separated numbers per probe, separated by "
                      "semicolons. The run fails when the computed "
                      "displacement of the last cycle differs from it by more "
                      "than 'Reference tolerance' times its length.");
    prm.declare_entry(
      "Reference probe stresses",
      "",
      Patterns::Anything(),
      "Known stresses at the 'Probe points' of subsection Output (for "
      "example from beam theory), one tensor of six comma-separated "
      "numbers 'xx, yy, zz, xy, xz, yz' per probe, separated by "
      "semicolons. The run fails when the computed stress of the last "
      "cycle differs from it by more than 'Stress reference tolerance' "
      "times its norm.");
    prm.declare_entry("Stress reference tolerance",
                      "0.02",
                      Patterns::Double(0),
                      "Relative tolerance of the probe stress check.");
    prm.declare_entry(
      "Maximum von Mises deviation",
      "0",
      Patterns::Double(0),
      "If positive (with 'Exact displacement'), the run fails when a "
      "body's largest von Mises stress differs from the exact one at "
      "its point by more than this, relative to the exact maximum.");
    prm.declare_entry("Reference tolerance",
                      "0.01",
                      Patterns::Double(0),
                      "Relative tolerance of the probe reference check.");
    prm.declare_entry(
      "Effectivity range",
      "",
      Patterns::List(Patterns::Double(0), 0, 2),
      "Two numbers 'low, high': the run fails if the effectivity of an "
      "error estimate (estimate / true error, printed where an exact "
      "answer is known: subsection Error estimate) falls outside. Empty: "
      "not checked.");
    prm.declare_entry(
      "Reference accuracy",
      "0",
      Patterns::Double(0),
      "How accurate the probe and frequency references are as answers "
      "of the elasticity problem itself (relative): 0 if they are not "
      "(beam theory, a coarser model, a conformal mesh of its own error). "
      "Where it is given, the error estimates of the probes and of the "
      "frequencies are compared with the references (their effectivity "
      "is printed) where the deviation is above 10 times it.");
    prm.declare_entry(
      "Reference frequencies",
      "",
      Patterns::List(Patterns::Double(0)),
      "Modal analysis: known frequencies in Hz of modes 1, 2, ... (beam "
      "theory, a conformal single-body model); 0 marks a rigid-body mode. "
      "The run fails when a computed frequency deviates by more than "
      "'Frequency tolerance' (relative), or a mode marked 0 is not a "
      "rigid-body mode.");
    prm.declare_entry("Frequency tolerance",
                      "0.005",
                      Patterns::Double(0),
                      "Relative tolerance of the reference frequency check.");
    prm.declare_entry(
      "Exact volume",
      "0",
      Patterns::Double(0),
      "If positive, the volume of the assembly (the sum over the "
      "bodies, on their geometry mappings) is compared with it and "
      "the run fails when the relative deviation of the last cycle "
      "exceeds 'Volume tolerance': a check of curved geometry "
      "(second-order gmsh meshes, manifolds, mapping degree).");
    prm.declare_entry(
      "Volume tolerance",
      "1e-6",
      Patterns::Double(0),
      "Largest relative deviation of the volume from 'Exact volume'.");
    prm.declare_entry(
      "Maximum solver iterations",
      "0",
      Patterns::Integer(0),
      "Static analysis with an iterative solver: the run fails when "
      "the solver needs more iterations than this (a bound, not a "
      "count: iteration counts change with the processor and the "
      "BLAS kernel). In test mode the solver line then says "
      "'iterations within N' instead of the count. 0: no bound.");
    prm.declare_entry(
      "Compare matrix-free operator",
      "false",
      Patterns::Bool(),
      "With the assembled stiffness matrix: also set up the "
      "matrix-free operator and compare K v of both for a fixed "
      "vector v (constraints eliminated); the run fails when they "
      "differ by more than 1e-12 relative.");
    prm.leave_subsection();
  }

  void
  VerificationParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Verification");
    exact_displacement   = prm.get("Exact displacement");
    frame                = Utilities::trim(prm.get("Frame"));
    max_stress_error     = prm.get_double("Maximum relative stress error");
    max_l2_error         = prm.get_double("Maximum relative L2 error");
    max_energy_error     = prm.get_double("Maximum relative energy error");
    refinement_cycles    = prm.get_integer("Refinement cycles");
    expected_l2_rate     = prm.get_double("Expected L2 rate");
    expected_energy_rate = prm.get_double("Expected energy rate");
    rate_tolerance       = prm.get_double("Rate tolerance");
    probe_tolerance      = prm.get_double("Reference tolerance");
    reference_accuracy   = prm.get_double("Reference accuracy");
    {
      const auto r = Utilities::string_to_double(
        Utilities::split_string_list(prm.get("Effectivity range")));
      MESHTIE_REQUIRE(
        r.empty() || (r.size() == 2 && r[0] <= r[1]),
        "Subsection Verification, entry 'Effectivity range': expected two "
        "numbers 'low, high' with low <= high, found '" +
          prm.get("Effectivity range") + "'.");
      effectivity_range = r;
    }
    reference_frequencies = Utilities::string_to_double(
      Utilities::split_string_list(prm.get("Reference frequencies")));
    frequency_tolerance        = prm.get_double("Frequency tolerance");
    max_solver_iterations      = prm.get_integer("Maximum solver iterations");
    compare_matrix_free        = prm.get_bool("Compare matrix-free operator");
    exact_volume               = prm.get_double("Exact volume");
    volume_tolerance           = prm.get_double("Volume tolerance");
    stress_reference_tolerance = prm.get_double("Stress reference tolerance");
    max_von_mises_deviation    = prm.get_double("Maximum von Mises deviation");
    probe_stress_references.clear();
    for (const auto &p :
         Utilities::split_string_list(prm.get("Reference probe stresses"), ';'))
      {
        const auto c = Utilities::split_string_list(p);
        MESHTIE_REQUIRE(
          c.size() == 6,
          "Subsection Verification, entry 'Reference probe stresses': '" + p +
            "' is not six comma-separated numbers 'xx, yy, zz, xy, xz, yz'.");
        const auto            v = Utilities::string_to_double(c);
        SymmetricTensor<2, 3> s;
        s[0][0] = v[0];
        s[1][1] = v[1];
        s[2][2] = v[2];
        s[0][1] = v[3];
        s[0][2] = v[4];
        s[1][2] = v[5];
        probe_stress_references.push_back(s);
      }
    probe_references.clear();
    for (const auto &p :
         Utilities::split_string_list(prm.get("Reference probe displacements"),
                                      ';'))
      {
        const auto c = Utilities::split_string_list(p);
        MESHTIE_REQUIRE(c.size() == 3,
                        "Subsection Verification, entry 'Reference probe "
                        "displacements': '" +
                          p +
                          "' is not three comma-separated "
                          "numbers.");
        const auto v = Utilities::string_to_double(c);
        probe_references.push_back(Point<3>(v[0], v[1], v[2]));
      }
    prm.leave_subsection();
  }

  void
  VerificationParameters::check() const
  {
    MESHTIE_REQUIRE(
      effectivity_range.empty() || !exact_displacement.empty() ||
        ((!probe_references.empty() || !reference_frequencies.empty()) &&
         reference_accuracy > 0),
      "Subsection Verification: 'Effectivity range' checks the error estimate "
      "against an exact answer, and there is none: give 'Exact displacement', "
      "or 'Probe references' or 'Reference frequencies' with their 'Reference "
      "accuracy', or remove the entry.");
    if (!exact_displacement.empty())
      check_expressions(exact_displacement,
                        3,
                        "Subsection Verification, entry 'Exact displacement'");
    MESHTIE_REQUIRE((max_l2_error == 0 && max_energy_error == 0 &&
                     max_stress_error == 0 && max_von_mises_deviation == 0 &&
                     expected_l2_rate == 0 && expected_energy_rate == 0) ||
                      !exact_displacement.empty(),
                    "Subsection Verification: error limits or expected rates "
                    "are set but 'Exact displacement' is empty; give the "
                    "exact field or remove the limits.");
    MESHTIE_REQUIRE((expected_l2_rate == 0 && expected_energy_rate == 0) ||
                      refinement_cycles >= 2,
                    "Subsection Verification: expected rates need "
                    "'Refinement cycles' of at least 2.");
  }
} // namespace meshtie
