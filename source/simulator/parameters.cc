#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/abaqus_deck.h>
#include <meshtie/simulator/parameter_file.h>
#include <meshtie/simulator/parameter_overrides.h>
#include <meshtie/simulator/parameters.h>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

namespace meshtie
{

  // ------------------------------------------------------------ Parameters

  void
  Parameters::declare_parameters(
    ParameterHandler                            &prm,
    const std::vector<std::string>              &materials,
    const std::vector<std::string>              &bodies,
    const std::vector<std::vector<std::string>> &bcs)
  {
    prm.declare_entry("Bodies",
                      "",
                      Patterns::List(Patterns::Anything()),
                      "Names of the bodies (parts) of the assembly; each gets "
                      "a subsection 'Body <name>' with its own mesh, order "
                      "and material. Required.");
    prm.declare_entry(
      "Input deck",
      "",
      Patterns::Anything(),
      "A CalculiX/Abaqus deck (.inp) that describes the scene: its "
      "nodes, hexahedra, sections, materials, *TIE, *BOUNDARY, *CLOAD, "
      "*DLOAD and steps are translated first, then this file's entries "
      "apply on top (e.g. 'Body defaults/Polynomial degree', Solver, "
      "Output). 'meshtie deck.inp' is this entry alone. The output folder "
      "keeps the translation as deck.prm and deck.msh.");
    prm.declare_entry(
      "Bodies from file",
      "",
      Patterns::Anything(),
      "A gmsh file of an assembly: every named physical volume "
      "becomes a body of that name (after those of 'Bodies'), "
      "reading its own volume of the file ('Source = gmsh', "
      "'Physical volume = <name>'); 'Body defaults' gives their "
      "material and order, a 'subsection Body <name>' anything "
      "else (boundary conditions, Transform).");
    prm.enter_subsection("Body defaults");
    prm.declare_entry(
      "Material",
      "",
      Patterns::Anything(),
      "The material of every body that does not name one (empty: "
      "the only material if 'Materials' lists one).");
    prm.declare_entry(
      "Polynomial degree",
      "",
      Patterns::Anything(),
      "The polynomial degree of every body that does not set one "
      "(empty: the bodies' default, 2).");
    prm.leave_subsection();
    prm.declare_entry("Materials",
                      "",
                      Patterns::List(Patterns::Anything()),
                      "Names of the materials; each gets a subsection "
                      "'Material <name>'.");
    prm.declare_entry(
      "Analysis",
      "static",
      Patterns::MultipleSelection("static|modal"),
      "'static': displacements under the loads. 'modal': natural "
      "frequencies and mode shapes (loads are ignored; prescribed "
      "displacements act as supports, with zero value). "
      "'static, modal': both in one run, sharing the meshes, the "
      "ties, the constraints and the stiffness matrix (the static "
      "analysis first; the supports must then hold every body). Only "
      "a modal analysis assembles a mass matrix.");
    prm.declare_entry("Test mode",
                      "false",
                      Patterns::Bool(),
                      "For regression tests: no banner, timings, memory "
                      "figures or graphics; no solver iteration counts or "
                      "residuals (they change with the processor and the BLAS "
                      "kernel: the run checks them against the tolerance and "
                      "'Maximum solver iterations' and prints a fixed word); "
                      "round-off-level figures printed as bounds.");
    for (const auto &m : materials)
      {
        prm.enter_subsection("Material " + m);
        MaterialParameters::declare_parameters(prm);
        prm.leave_subsection();
      }
    for (unsigned int b = 0; b < bodies.size(); ++b)
      {
        prm.enter_subsection("Body " + bodies[b]);
        BodyParameters::declare_parameters(prm, bcs[b]);
        prm.leave_subsection();
      }
    prm.enter_subsection("Loads");
    prm.declare_entry("Gravity",
                      "0, 0, 0",
                      Patterns::List(Patterns::Double(), 3, 3),
                      "Acceleration of gravity, in length per time squared; "
                      "each body feels density times this vector per "
                      "volume.");
    prm.declare_entry(
      "Point forces",
      "",
      Patterns::Anything(),
      "Forces at points of the assembly, each 'x, y, z : Fx, Fy, Fz' in scene "
      "coordinates, separated by semicolons (CalculiX's and Abaqus' *CLOAD "
      "on single nodes). A force acts on the cell that holds its point (of "
      "the first body in the order of 'Bodies' where bodies touch) as the "
      "forces N_i(x) F on that cell's nodes. The exact solution of a point "
      "force has infinite energy: the displacement under it grows without "
      "bound as the mesh is refined, so the figures at the point and the "
      "energy error estimate measure the mesh there; read the results away "
      "from it (Saint-Venant), or spread the force over a face ('force' "
      "boundary condition).");
    prm.leave_subsection();
    ContactParameters::declare_parameters(prm);
    ModalParameters::declare_parameters(prm);
    SolverParameters::declare_parameters(prm);
    OutputParameters::declare_parameters(prm);
    VerificationParameters::declare_parameters(prm);
    ErrorEstimateParameters::declare_parameters(prm);
    TargetAccuracyParameters::declare_parameters(prm);
  }

  const MaterialParameters &
  Parameters::material_of(const BodyParameters &body) const
  {
    for (const auto &m : materials)
      if (m.name == body.material)
        return m;
    throw InputError("Body '" + body.name + "' refers to an unknown material.");
  }

  void
  Parameters::resolve_names()
  {
    for (const auto &named : contact.surface_names)
      for (const auto &b : bodies)
        if (b.name == named.first)
          {
            const auto names = b.mesh.boundary_names();
            for (const auto &n : named.second)
              {
                const auto  it = names.find(n);
                std::string have;
                for (const auto &k : names)
                  have += (have.empty() ? "" : ", ") + k.first;
                MESHTIE_REQUIRE(
                  it != names.end(),
                  "Subsection Contact, entry 'Contact surfaces': body '" +
                    b.name + "' has no boundary named '" + n +
                    "'; its names are " +
                    (have.empty() ? std::string("none") : have) + ".");
                contact.surfaces[b.name].push_back(it->second);
              }
          }
    // a name given for a body that does not exist: check() names it
    for (const auto &named : contact.surface_names)
      contact.surfaces[named.first];
    // gmsh: the physical groups the run uses, for entities in several groups
    std::map<std::string, std::set<int>> volumes_of_file;
    for (const auto &b : bodies)
      if (b.mesh.source == MeshParameters::Source::gmsh)
        {
          const int tag = b.mesh.physical_volume_tag(b.name);
          if (tag >= 0)
            volumes_of_file[b.mesh.file_name].insert(tag);
        }
    for (auto &b : bodies)
      if (b.mesh.source == MeshParameters::Source::gmsh)
        {
          b.mesh.run_volume_tags = volumes_of_file[b.mesh.file_name];
          b.mesh.used_surface_tags.clear();
          for (const auto &bc : b.boundary_conditions)
            b.mesh.used_surface_tags.insert(bc.boundary_ids.begin(),
                                            bc.boundary_ids.end());
          const auto it = contact.surfaces.find(b.name);
          if (it != contact.surfaces.end())
            b.mesh.used_surface_tags.insert(it->second.begin(),
                                            it->second.end());
          for (const auto &r : b.mesh.refinement_toward())
            b.mesh.used_surface_tags.insert(r.first);
        }
    // 'Quantity = reaction' of the scene's only support
    if (target.quantity == TargetAccuracyParameters::Quantity::reaction &&
        target.reaction.empty())
      {
        const auto supports = support_names();
        if (supports.size() == 1)
          target.reaction = supports[0];
      }
  }

  std::vector<std::string>
  Parameters::support_names() const
  {
    std::vector<std::string> supports;
    for (const auto &b : bodies)
      for (const auto &bc : b.boundary_conditions)
        if (bc.type == BoundaryConditionParameters::Type::fixed ||
            bc.type == BoundaryConditionParameters::Type::displacement ||
            bc.type == BoundaryConditionParameters::Type::normal_displacement)
          supports.push_back(b.name + "/" + bc.name);
    return supports;
  }

  const TransformParameters &
  Parameters::verification_frame() const
  {
    static const TransformParameters identity;
    for (const auto &b : bodies)
      if (b.name == verification.frame)
        return b.transform;
    return identity;
  }

  void
  Parameters::map_verification_to_scene()
  {
    const TransformParameters &t = verification_frame();
    for (auto &p : output.probe_points)
      p = t.apply(p);
    for (auto &r : verification.probe_references)
      r = t.scale * t.rotate(r);
    // stresses turn as tensors (a scaled scene with scaled displacements
    // has the same strains)
    Tensor<2, 3> rot;
    for (unsigned int k = 0; k < 3; ++k)
      {
        Tensor<1, 3> e;
        e[k]                 = 1;
        const Tensor<1, 3> c = t.rotate(e);
        for (unsigned int i = 0; i < 3; ++i)
          rot[i][k] = c[i];
      }
    for (auto &s : verification.probe_stress_references)
      {
        const Tensor<2, 3> turned =
          rot * static_cast<Tensor<2, 3>>(s) * transpose(rot);
        s = symmetrize(turned);
      }
  }
} // namespace meshtie
