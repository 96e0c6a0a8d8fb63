// Parameters::check(): every subsection's own checks, then those across
// subsections (what one entry means for another), before any work.
#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/simulator/parameters.h>
#include <meshtie/solvers/solver_plan.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

namespace meshtie
{
  void
  Parameters::check() const
  {
    check_bodies();
    check_verification();
    check_error_estimate();
    check_contact_names();
    check_loads();
    check_solver();
    check_mixed_formulation();
    check_modal_entries();
    check_names_and_references();
  }

  /** The materials, each body against them, and bodies that share a gmsh file.
   */
  void
  Parameters::check_bodies() const
  {
    for (const auto &m : materials)
      m.check();
    for (const auto &b : bodies)
      {
        std::string known;
        for (const auto &m : materials)
          known += (known.empty() ? "" : ", ") + m.name;
        MESHTIE_REQUIRE(!b.material.empty(),
                        "Body '" + b.name +
                          "' has no material. Set 'Material' in subsection "
                          "'Body " +
                          b.name + "' to one of: " +
                          (known.empty() ? std::string("(none declared; add "
                                                       "'set Materials = "
                                                       "...')") :
                                           known) +
                          ".");
        bool found = false;
        for (const auto &m : materials)
          found = found || (m.name == b.material);
        MESHTIE_REQUIRE(found,
                        "Body '" + b.name + "': 'Material' is '" + b.material +
                          "', which is not in the list 'Materials' (" + known +
                          "). Add it to 'Materials' and describe it in "
                          "subsection 'Material " +
                          b.material + "'.");
        b.check();
      }
    // one gmsh file feeding several bodies: each takes its own physical volume
    for (unsigned int i = 0; i < bodies.size(); ++i)
      for (unsigned int j = i + 1; j < bodies.size(); ++j)
        {
          const MeshParameters &a = bodies[i].mesh, &b = bodies[j].mesh;
          if (a.source != MeshParameters::Source::gmsh ||
              b.source != MeshParameters::Source::gmsh)
            continue;
          std::error_code ec1, ec2;
          const auto pa = std::filesystem::weakly_canonical(a.file_name, ec1);
          const auto pb = std::filesystem::weakly_canonical(b.file_name, ec2);
          if (ec1 || ec2 || pa != pb)
            continue;
          MESHTIE_REQUIRE(
            !a.physical_volume.empty() && !b.physical_volume.empty(),
            "Bodies '" + bodies[i].name + "' and '" + bodies[j].name +
              "' are both read from the gmsh file '" + a.file_name + "' and " +
              (a.physical_volume.empty() && b.physical_volume.empty() ?
                 std::string("neither selects") :
                 "'" +
                   (a.physical_volume.empty() ? bodies[i].name :
                                                bodies[j].name) +
                   "' does not select") +
              " a 'Physical volume' (subsection Mesh): every cell would be there "
              "twice. Give each body the physical volume (name or tag) of its part.");
          MESHTIE_REQUIRE(
            a.physical_volume_tag(bodies[i].name) !=
              b.physical_volume_tag(bodies[j].name),
            "Bodies '" + bodies[i].name + "' and '" + bodies[j].name +
              "' both select the physical volume '" + a.physical_volume +
              "' of the gmsh file '" + a.file_name +
              "': every cell of it would be there twice. Give each body its "
              "own part.");
        }
  }

  /** Subsection Verification and the target mode against the run. */
  void
  Parameters::check_verification() const
  {
    verification.check();
    MESHTIE_REQUIRE(
      verification.effectivity_range.empty() ||
        ((statics || (modal && error_estimate.modes)) &&
         error_estimate.method != ErrorEstimateParameters::Method::none),
      "Subsection Verification: 'Effectivity range' checks the error estimate, "
      "and this run makes none ('Method = none' in subsection Error estimate, "
      "or a modal analysis alone with 'Modes = false'). Remove the entry.");
    if (target.enabled())
      {
        const std::string where =
          "Subsection Target accuracy, 'Quantity = " + target.quantity_name() +
          "': ";
        const bool of_modes =
          target.quantity == TargetAccuracyParameters::Quantity::frequency;
        MESHTIE_REQUIRE(
          statics || of_modes,
          where +
            "the target mode refines a static analysis for this quantity, "
            "and this run has none ('Analysis'). Add 'static' to 'Analysis', "
            "or set 'Quantity = none'.");
        if (of_modes)
          {
            MESHTIE_REQUIRE(
              modal,
              where + "a frequency comes from the modal analysis, and this run "
                      "has none ('Analysis'). Add 'modal' to 'Analysis'.");
            MESHTIE_REQUIRE(
              error_estimate.modes,
              where +
                "the target mode needs the error estimate of the modes, "
                "and 'Modes = false' in subsection Error estimate turns it "
                "off. Remove that entry.");
            MESHTIE_REQUIRE(
              target.mode < modes.n_modes,
              where + "the modal analysis computes " +
                std::to_string(modes.n_modes) +
                " modes ('Number of modes' in subsection Modal analysis). Ask "
                "for at least " +
                std::to_string(target.mode + 1) + ".");
          }
        MESHTIE_REQUIRE(
          error_estimate.method != ErrorEstimateParameters::Method::none,
          where +
            "the target mode needs the error estimate, and 'Method = none' "
            "in subsection Error estimate turns it off. Remove that entry.");
        MESHTIE_REQUIRE(
          verification.refinement_cycles == 1,
          where +
            "the target mode chooses its own refinement, and 'Refinement "
            "cycles' in subsection Verification asks for " +
            std::to_string(verification.refinement_cycles) +
            " uniform ones. Remove one of the two.");
        for (const auto &b : bodies)
          MESHTIE_REQUIRE(
            b.fe_degree < 8,
            where + "body '" + b.name +
              "' has 'Polynomial degree' = 8, and the "
              "estimate the target mode refines by needs p + 1. Start from a "
              "lower degree (the mode raises it where it pays).");
        if (target.quantity == TargetAccuracyParameters::Quantity::probe)
          MESHTIE_REQUIRE(
            target.probe < output.probe_points.size(),
            where + "subsection Output has " +
              std::to_string(output.probe_points.size()) +
              " 'Probe points'. Name one of them (probe 1 is the first), or add "
              "the point.");
        if (target.quantity == TargetAccuracyParameters::Quantity::reaction)
          {
            const std::vector<std::string> supports = support_names();
            std::string                    list;
            for (const auto &n : supports)
              list += (list.empty() ? "" : ", ") + n;
            MESHTIE_REQUIRE(
              !target.reaction.empty(),
              where +
                "name the support, as 'reaction body/condition' (the "
                "scene's supports: " +
                (list.empty() ? std::string("none") : list) + ").");
            MESHTIE_REQUIRE(
              std::find(supports.begin(), supports.end(), target.reaction) !=
                supports.end(),
              where + "there is no support '" + target.reaction +
                "'; the scene's supports (body/condition of type fixed, "
                "displacement or normal displacement): " +
                (list.empty() ? std::string("none") : list) + ".");
          }
      }
  }

  /** The error estimate against the analyses and the orders. */
  void
  Parameters::check_error_estimate() const
  {
    if (error_estimate.method ==
        ErrorEstimateParameters::Method::p_hierarchical)
      {
        MESHTIE_REQUIRE(
          statics || (modal && error_estimate.modes),
          "Subsection Error estimate: 'Method = p-hierarchical' estimates the "
          "error of a static analysis or of the modes, and this run has "
          "neither (a modal analysis alone with 'Modes = false'). Remove the "
          "entry, or set 'Modes = true'.");
        for (const auto &b : bodies)
          MESHTIE_REQUIRE(
            b.fe_degree < 8,
            "Subsection Error estimate: 'Method = p-hierarchical' solves the "
            "scene again with every order raised by one, but body '" +
              b.name +
              "' has 'Degree' = 8, the highest order. Use "
              "'Method = automatic' (no estimate then) or a lower degree.");
      }
  }

  /** The bodies that the contact pairs name. */
  void
  Parameters::check_contact_names() const
  {
    for (const auto &list : {contact.pairs, contact.excluded})
      for (const auto &pair : list)
        for (const auto &name : {pair.first, pair.second})
          {
            bool found = false;
            for (const auto &b : bodies)
              found = found || b.name == name;
            MESHTIE_REQUIRE(found,
                            "Subsection Contact: the pair '" + pair.first +
                              ":" + pair.second + "' names the body '" + name +
                              "', which is not in the list 'Bodies'.");
          }
    for (const auto &pm : contact.pair_methods)
      for (const auto &name : {pm.first.first, pm.first.second})
        {
          bool found = false;
          for (const auto &b : bodies)
            found = found || b.name == name;
          MESHTIE_REQUIRE(
            found,
            "Subsection Contact, entry 'Pair tie methods': the pair '" +
              pm.first.first + ":" + pm.first.second + "' names the body '" +
              name + "', which is not in the list 'Bodies'.");
        }
  }

  /** Loads and densities against the analyses. */
  void
  Parameters::check_loads() const
  {
    if (gravity.norm() > 0)
      for (const auto &b : bodies)
        MESHTIE_REQUIRE(
          material_of(b).density > 0,
          "Subsection Loads: 'Gravity' is set, but material '" + b.material +
            "' of body '" + b.name +
            "' has no 'Density' (0), so gravity would load it with nothing. Set "
            "'Density' in subsection 'Material " +
            b.material + "'.");
    MESHTIE_REQUIRE(statics || point_forces.empty(),
                    "Subsection Loads: 'Point forces' are set, but 'Analysis = "
                    "modal' solves no static problem (natural modes take no "
                    "loads), so they would do nothing. Remove them, or add "
                    "'static' to 'Analysis'.");
    if (modal)
      for (const auto &m : materials)
        MESHTIE_REQUIRE(
          m.density > 0,
          "Material '" + m.name + "': 'Density' is " +
            std::to_string(m.density) +
            ", but a modal analysis needs a positive density. Set "
            "'Density' in subsection 'Material " +
            m.name + "'.");
  }

  /** The static solver's entries against the solver it is and the analyses,
   * and the modal solver's against each other (solvers/solver_plan.cc). */
  void
  Parameters::check_solver() const
  {
    check_solver_entries(solver, modes, statics, modal);
  }

  /** Bodies of the mixed u-p formulation against the matrix-free entries. */
  void
  Parameters::check_mixed_formulation() const
  {
    for (const auto &b : bodies)
      if (material_of(b).mixed())
        {
          const std::string what =
            solver.type == SolverParameters::Type::matrix_free ?
              "'Type = matrix-free'" :
            modal && modes.inner_solver ==
                       ModalParameters::InnerSolver::matrix_free ?
              "'Inner solver = matrix-free' (subsection 'Modal analysis')" :
            solver.preconditioner ==
                SolverParameters::Preconditioner::p_multigrid ?
              "'Preconditioner = p-multigrid'" :
            verification.compare_matrix_free ?
              "'Compare matrix-free operator' (subsection Verification)" :
              "";
          MESHTIE_REQUIRE(
            what.empty(),
            "Material '" + b.material + "' of body '" + b.name +
              "' uses the mixed u-p formulation (" +
              (material_of(b).formulation ==
                   MaterialParameters::Formulation::mixed ?
                 std::string("'Formulation = mixed'") :
                 "nu = " + num(material_of(b).poissons_ratio) +
                   " > 0.49 with 'Formulation = automatic'") +
              "), which the matrix-free operator does not have, and the run "
              "asks for " +
              what +
              ". Set 'Type = automatic' (or AMG-CG, or "
              "direct) and 'Preconditioner = automatic' in subsection Solver" +
              (modal ?
                 std::string(", 'Inner solver = automatic' (or direct, or "
                             "AMG-CG) for the modes,") :
                 std::string()) +
              " and leave 'Compare matrix-free operator' off, or set 'Formulation = "
              "displacement' in subsection 'Material " +
              b.material +
              "' (which locks and is badly conditioned as nu approaches 0.5).");
        }
  }

  /** Entries of the modal analysis against each other. */
  void
  Parameters::check_modal_entries() const
  {
    MESHTIE_REQUIRE(
      !modal || verification.refinement_cycles == 1,
      "Subsection Verification: 'Refinement cycles' above 1 is only "
      "available for 'Analysis = static' (without 'modal').");
  }

  /** Contact surfaces, the slave side, the probe references and the frame. */
  void
  Parameters::check_names_and_references() const
  {
    for (const auto &surface : contact.surfaces)
      {
        bool found = false;
        for (const auto &b : bodies)
          found = found || b.name == surface.first;
        MESHTIE_REQUIRE(
          found,
          "Subsection Contact, entry 'Contact surfaces' names the body '" +
            surface.first + "', which is not in the list 'Bodies'.");
      }
    MESHTIE_REQUIRE(!contact.slave_as_listed || !contact.pairs.empty(),
                    "Subsection Contact: 'Slave side = first listed' needs the "
                    "pairs in 'Tie pairs'.");
    MESHTIE_REQUIRE(verification.probe_stress_references.empty() ||
                      verification.probe_stress_references.size() ==
                        output.probe_points.size(),
                    "Subsection Verification: 'Reference probe stresses' has " +
                      std::to_string(
                        verification.probe_stress_references.size()) +
                      " tensors but subsection Output has " +
                      std::to_string(output.probe_points.size()) +
                      " 'Probe points'; give one tensor per probe point.");
    MESHTIE_REQUIRE(
      verification.probe_references.empty() ||
        verification.probe_references.size() == output.probe_points.size(),
      "Subsection Verification: 'Reference probe displacements' has " +
        std::to_string(verification.probe_references.size()) +
        " vectors but subsection Output has " +
        std::to_string(output.probe_points.size()) +
        " 'Probe points'; give one reference per probe.");
    if (!verification.frame.empty())
      {
        std::string known;
        bool        found = false;
        for (const auto &b : bodies)
          {
            known += (known.empty() ? "" : ", ") + b.name;
            found = found || b.name == verification.frame;
          }
        MESHTIE_REQUIRE(
          found,
          "Subsection Verification, entry 'Frame': '" + verification.frame +
            "' is not a body; expected empty (scene coordinates) or one "
            "of: " +
            known + ".");
      }
  }
} // namespace meshtie
