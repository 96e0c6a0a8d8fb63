#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/simulator/target_parameters.h>

namespace meshtie
{
  std::string
  TargetAccuracyParameters::quantity_name() const
  {
    switch (quantity)
      {
        case Quantity::energy:
          return "energy norm";
        case Quantity::strain_energy:
          return "strain energy";
        case Quantity::probe:
          return "probe " + std::to_string(probe + 1);
        case Quantity::reaction:
          return "reaction " + reaction;
        case Quantity::frequency:
          return "frequency of mode " + std::to_string(mode + 1);
        default:
          return "none";
      }
  }

  void
  TargetAccuracyParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Target accuracy");
    prm.declare_entry(
      "Quantity",
      "none",
      Patterns::Anything(),
      "What the run refines for: 'energy' (the energy norm of the whole "
      "assembly), 'strain energy', 'probe N' (the displacement at the N-th of "
      "'Probe points' in subsection Output; 'probe' is the first) or 'reaction "
      "body/condition' (the total reaction of a support), or 'frequency N' (the "
      "frequency of mode N of the modal analysis, numbered as in its table, the "
      "rigid-body modes of a free assembly first). The run starts from "
      "the meshes and orders of the bodies, estimates the error (p-hierarchical, "
      "subsection Error estimate), and refines until the estimated relative "
      "error of the quantity is at most 'Relative accuracy' or a budget ends "
      "it. 'none': no target, the run solves what it is given.");
    prm.declare_entry(
      "Relative accuracy",
      "1e-3",
      Patterns::Double(1e-12, 1),
      "The relative error asked for: of the quantity against its own "
      "size (the displacement of a probe, the reaction, the energy norm).");
    prm.declare_entry(
      "Refinement",
      "automatic",
      Patterns::Selection("automatic|p|h"),
      "How a step refines. 'p': the order of the bodies that hold the marked "
      "error; 'h': the marked cells split into 8; 'automatic' (hp): per body, "
      "the order where the error is smooth (it fell fast when the order was "
      "raised), the mesh where it is singular (it did not): a generated box "
      "whose singular error sits at its faces first graded toward them (cell "
      "sizes halving toward the face, no new DoFs), else the singular marked "
      "cells split into 8.");
    prm.declare_entry(
      "Marking fraction",
      "0.5",
      Patterns::Double(0.05, 1),
      "Doerfler marking: the cells with the largest indicators that "
      "together hold this fraction of the squared error estimate are "
      "refined (their body's order, or the cells).");
    prm.declare_entry(
      "Maximum DoFs",
      "0",
      Patterns::Integer(0),
      "No step is started that would have more DoFs than this (predicted "
      "from the refinement chosen; its estimate solves about "
      "((p + 2) / (p + 1))^3 times as many); 0: as many as the memory "
      "allows.");
    prm.declare_entry(
      "Maximum wall time",
      "0",
      Patterns::Double(0),
      "Seconds: no step is started that would end after this (its time "
      "predicted from the last step's); 0: no limit.");
    prm.declare_entry("Maximum steps",
                      "12",
                      Patterns::Integer(1, 100),
                      "Solves (each with its estimate) at most.");
    prm.declare_entry(
      "Fail if not met",
      "true",
      Patterns::Bool(),
      "Whether a budget that ends the run before the target is met makes "
      "it fail (exit status 1, after the results of the last step are "
      "written); 'false': a warning.");
    prm.leave_subsection();
  }

  void
  TargetAccuracyParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Target accuracy");
    const std::string q = Utilities::trim(prm.get("Quantity"));
    const std::string usage =
      "give 'none', 'energy', 'strain energy', 'probe N', 'reaction body/condition' or "
      "'frequency N'.";
    if (q == "none" || q.empty())
      quantity = Quantity::none;
    else if (q == "energy" || q == "energy norm")
      quantity = Quantity::energy;
    else if (q == "strain energy")
      quantity = Quantity::strain_energy;
    else if (q.compare(0, 5, "probe") == 0)
      {
        quantity              = Quantity::probe;
        const std::string n   = Utilities::trim(q.substr(5));
        int               idx = 1;
        if (!n.empty())
          {
            try
              {
                std::size_t used = 0;
                idx              = std::stoi(n, &used);
                MESHTIE_REQUIRE(used == n.size(), "");
              }
            catch (...)
              {
                throw InputError(
                  "Subsection Target accuracy, entry 'Quantity' = '" + q +
                  "': '" + n +
                  "' is not a probe number (1 for the first of "
                  "'Probe points'); " +
                  usage);
              }
          }
        MESHTIE_REQUIRE(idx >= 1,
                        "Subsection Target accuracy, entry 'Quantity' = '" + q +
                          "': probes are numbered from 1; " + usage);
        probe = idx - 1;
      }
    else if (q.compare(0, 9, "frequency") == 0)
      {
        quantity              = Quantity::frequency;
        const std::string n   = Utilities::trim(q.substr(9));
        int               idx = 0;
        try
          {
            std::size_t used = 0;
            idx              = std::stoi(n, &used);
            MESHTIE_REQUIRE(used == n.size(), "");
          }
        catch (...)
          {
            throw InputError(
              "Subsection Target accuracy, entry 'Quantity' = '" + q + "': '" +
              n +
              "' is not a mode number (as in the mode table: 7 for the first "
              "elastic mode of a free assembly); " +
              usage);
          }
        MESHTIE_REQUIRE(idx >= 1,
                        "Subsection Target accuracy, entry 'Quantity' = '" + q +
                          "': modes are numbered from 1; " + usage);
        mode = idx - 1;
      }
    else if (q.compare(0, 8, "reaction") == 0)
      {
        quantity = Quantity::reaction;
        reaction = Utilities::trim(q.substr(8));
      }
    else
      throw InputError("Subsection Target accuracy, entry 'Quantity' = '" + q +
                       "' is not a quantity meshtie can refine for; " + usage);
    relative_accuracy   = prm.get_double("Relative accuracy");
    const std::string r = prm.get("Refinement");
    refinement          = r == "p" ? Refinement::p :
                          r == "h" ? Refinement::h :
                                     Refinement::automatic;
    marking_fraction    = prm.get_double("Marking fraction");
    max_dofs            = prm.get_integer("Maximum DoFs");
    max_time            = prm.get_double("Maximum wall time");
    max_steps           = prm.get_integer("Maximum steps");
    fail_if_not_met     = prm.get_bool("Fail if not met");
    prm.leave_subsection();
  }
} // namespace meshtie
