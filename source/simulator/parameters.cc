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
  namespace
  {
    /** Temporary files of this process, removed when it ends (std::exit too).
     */
    std::vector<std::string> &
    temporary_files()
    {
      static std::vector<std::string> files;
      return files;
    }

    void
    remove_temporary_files()
    {
      for (const auto &f : temporary_files())
        std::remove(f.c_str());
    }

    /** A new temporary file of this process (rank) holding @p text. */
    std::string
    write_temporary_file(const std::string &text, const std::string &suffix)
    {
      if (temporary_files().empty())
        std::atexit(remove_temporary_files);
      std::error_code       ec;
      std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
      if (ec)
        dir = ".";
      const std::string name =
        (dir / ("meshtie-" + std::to_string(getpid()) + "-" +
                std::to_string(temporary_files().size()) + suffix))
          .string();
      std::ofstream out(name, std::ios::binary);
      out << text;
      out.close();
      MESHTIE_REQUIRE(out.good(),
                      "cannot write the temporary file '" + name +
                        "' (the mesh of the deck); "
                        "set TMPDIR to a writable folder with space.");
      temporary_files().push_back(name);
      return name;
    }
  } // namespace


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

  namespace
  {
    std::vector<std::string>
    names_of(const std::string &list, const std::string &entry)
    {
      auto                  names = Utilities::split_string_list(list);
      std::set<std::string> seen;
      for (const auto &n : names)
        {
          MESHTIE_REQUIRE(!n.empty(),
                          "Entry '" + entry + "' has an empty name.");
          MESHTIE_REQUIRE(seen.insert(n).second,
                          "Entry '" + entry + "' lists the name '" + n +
                            "' twice; names must be unique.");
        }
      return names;
    }

    /** Turn a deal.II exception into the text of its message only. */
    std::string
    message_of(const ExceptionBase &e)
    {
      std::ostringstream o;
      e.print_info(o);
      std::string s = o.str();
      while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
        s.pop_back();
      while (!s.empty() && (s.front() == '\n' || s.front() == ' '))
        s.erase(s.begin());
      return s;
    }
  } // namespace

  void
  Parameters::read(const std::string              &filename,
                   ParameterHandler               &prm,
                   const std::vector<std::string> &raw_overrides,
                   const std::string              *text)
  {
    input_file = filename;
    overrides.clear();
    std::string             parse_text;
    std::vector<LineOrigin> origin;
    try
      {
        // the text, read once: every pass parses it, the output folder copies
        // it
        if (text != nullptr)
          input_text = *text;
        else if (is_abaqus_deck(filename))
          input_text =
            "# meshtie " + filename + "\nset Input deck = " + filename + "\n";
        else
          {
            std::ifstream in(filename, std::ios::binary);
            MESHTIE_REQUIRE(in.good(),
                            "cannot open the parameter file '" + filename +
                              "'. Check its path and permissions.");
            std::ostringstream all;
            all << in.rdbuf();
            input_text = all.str();
          }
        check_file_structure(filename, input_text);
        // what the reader parses: the text with its includes in place
        parse_text = expand_includes(input_text, filename, origin);
        const std::vector<ParameterOverride> over =
          parse_overrides(raw_overrides);
        for (const auto &o : over)
          overrides.push_back(o.text);
        // Pre-scan 0: a CalculiX/Abaqus deck, translated and read first
        {
          ParameterHandler scan;
          scan.declare_entry("Input deck", "", Patterns::Anything());
          {
            std::istringstream in(parse_text);
            scan.parse_input(in, filename, "", true);
          }
          apply_overrides(scan, over, false);
          const std::string deck = Utilities::trim(scan.get("Input deck"));
          deck_file = deck.empty() ? "" : resolve_input_path(deck, filename);
        }
        if (!deck_file.empty())
          {
            const DeckTranslation t =
              translate_abaqus_deck(deck_file, "@DECK_MESH@");
            const std::string mesh_file = write_temporary_file(t.mesh, ".msh");
            const std::string marker    = "@DECK_MESH@";
            const auto        at        = t.parameters.find(marker);
            std::string       run_text  = t.parameters;
            deck_parameters             = t.parameters;
            run_text.replace(at, marker.size(), mesh_file);
            deck_parameters.replace(at, marker.size(), "deck.msh");
            deck_mesh  = t.mesh;
            deck_notes = t.notes;
            std::vector<LineOrigin> deck_origin;
            for (unsigned int
                   l = 0,
                   n = std::count(run_text.begin(), run_text.end(), '\n');
                 l < n;
                 ++l)
              deck_origin.push_back(
                {"the translation of deck '" + deck_file + "'", l + 1});
            origin.insert(origin.begin(),
                          deck_origin.begin(),
                          deck_origin.end());
            parse_text = run_text + parse_text;
          }
        // Pre-scan 1: the names of materials and bodies.
        std::vector<std::string> material_names, body_names;
        std::string assembly_file, default_material, default_degree;
        {
          ParameterHandler scan;
          scan.declare_entry("Bodies", "", Patterns::Anything());
          scan.declare_entry("Bodies from file", "", Patterns::Anything());
          scan.declare_entry("Materials", "", Patterns::Anything());
          scan.enter_subsection("Body defaults");
          scan.declare_entry("Material", "", Patterns::Anything());
          scan.declare_entry("Polynomial degree", "", Patterns::Anything());
          scan.leave_subsection();
          {
            std::istringstream in(parse_text);
            scan.parse_input(in, filename, "", true);
          }
          apply_overrides(scan, over, false);
          body_names     = names_of(scan.get("Bodies"), "Bodies");
          material_names = names_of(scan.get("Materials"), "Materials");
          assembly_file =
            resolve_input_path(Utilities::trim(scan.get("Bodies from file")),
                               filename);
          scan.enter_subsection("Body defaults");
          default_material = Utilities::trim(scan.get("Material"));
          default_degree   = Utilities::trim(scan.get("Polynomial degree"));
          scan.leave_subsection();
          if (default_material.empty() && material_names.size() == 1)
            default_material = material_names[0];
        }
        // the named physical volumes of 'Bodies from file', in the order of
        // their tags
        std::vector<std::string> file_bodies;
        if (!assembly_file.empty())
          {
            MESHTIE_REQUIRE(
              std::ifstream(assembly_file).good(),
              "cannot open the gmsh file '" + assembly_file +
                "' of the top-level entry 'Bodies from file'. Check the path "
                "(a relative one starts at the directory meshtie runs in, then "
                "at the parameter file's folder).");
            MeshParameters m;
            m.file_name = assembly_file;
            std::vector<std::pair<int, std::string>> by_tag;
            for (const auto &n : m.gmsh_physical_names(3))
              by_tag.emplace_back(n.second, n.first);
            std::sort(by_tag.begin(), by_tag.end());
            MESHTIE_REQUIRE(
              !by_tag.empty(),
              "the gmsh file '" + assembly_file +
                "' of 'Bodies from file' has no "
                "named physical volumes; name the parts in gmsh "
                "(Physical Volume(\"bracket\") = {...};) or list the bodies in "
                "'Bodies' with their own meshes.");
            for (const auto &t : by_tag)
              {
                MESHTIE_REQUIRE(
                  std::find(body_names.begin(), body_names.end(), t.second) ==
                    body_names.end(),
                  "the body '" + t.second +
                    "' is listed in 'Bodies' and is a "
                    "physical volume of 'Bodies from file' = '" +
                    assembly_file +
                    "'; remove it from 'Bodies' (its subsection 'Body " +
                    t.second + "' still applies).");
                body_names.push_back(t.second);
                file_bodies.push_back(t.second);
              }
          }
        MESHTIE_REQUIRE(!body_names.empty(),
                        "the top-level entry 'Bodies' is empty or missing. "
                        "Name at least one body, e.g. 'set Bodies = beam', "
                        "and describe it in 'subsection Body beam'.");
        // Pre-scan 2: the names of each body's boundary conditions.
        std::vector<std::vector<std::string>> bc_names(body_names.size());
        {
          ParameterHandler scan;
          for (const auto &b : body_names)
            {
              scan.enter_subsection("Body " + b);
              scan.declare_entry("Boundary conditions",
                                 "",
                                 Patterns::Anything());
              scan.leave_subsection();
            }
          {
            std::istringstream in(parse_text);
            scan.parse_input(in, filename, "", true);
          }
          apply_overrides(scan, over, false);
          for (unsigned int i = 0; i < body_names.size(); ++i)
            {
              scan.enter_subsection("Body " + body_names[i]);
              bc_names[i] =
                names_of(scan.get("Boundary conditions"),
                         "Body " + body_names[i] + "/Boundary conditions");
              scan.leave_subsection();
            }
        }

        declare_parameters(prm, material_names, body_names, bc_names);
        // defaults of the bodies, before the file's own values
        for (const auto &b : body_names)
          {
            prm.enter_subsection("Body " + b);
            if (!default_material.empty())
              prm.set("Material", default_material);
            if (!default_degree.empty())
              {
                MESHTIE_REQUIRE(
                  Patterns::Integer(1, 8).match(default_degree),
                  "Subsection Body defaults, entry 'Polynomial degree': '" +
                    default_degree + "' is not an integer from 1 to 8.");
                prm.set("Polynomial degree", default_degree);
              }
            if (std::find(file_bodies.begin(), file_bodies.end(), b) !=
                file_bodies.end())
              {
                prm.enter_subsection("Mesh");
                prm.set("Source", "gmsh");
                prm.set("File name", assembly_file);
                prm.set("Physical volume", b);
                prm.leave_subsection();
              }
            prm.leave_subsection();
          }
        {
          std::istringstream in(parse_text);
          prm.parse_input(in, filename, "", false);
          prm.assert_that_entries_have_been_set();
        }
        apply_overrides(prm, over, true);

        test_mode = prm.get_bool("Test mode");
        materials.clear();
        for (const auto &m : material_names)
          {
            MaterialParameters mp;
            mp.name = m;
            prm.enter_subsection("Material " + m);
            mp.parse_parameters(prm);
            prm.leave_subsection();
            materials.push_back(mp);
          }
        bodies.clear();
        for (const auto &b : body_names)
          {
            BodyParameters bp;
            bp.name = b;
            prm.enter_subsection("Body " + b);
            bp.parse_parameters(prm);
            bp.mesh.every_volume_a_body =
              std::find(file_bodies.begin(), file_bodies.end(), bp.name) !=
              file_bodies.end();
            prm.leave_subsection();
            if (bp.mesh.source == MeshParameters::Source::gmsh)
              bp.mesh.file_name =
                resolve_input_path(bp.mesh.file_name, filename);
            bodies.push_back(bp);
          }
        prm.enter_subsection("Loads");
        gravity = parse_tensor(prm.get("Gravity"));
        point_forces.clear();
        for (const auto &item :
             Utilities::split_string_list(prm.get("Point forces"), ';'))
          {
            const std::string where =
              "Subsection Loads, entry 'Point forces': '" + item + "'";
            const auto colon = item.find(':');
            MESHTIE_REQUIRE(colon != std::string::npos &&
                              item.find(':', colon + 1) == std::string::npos,
                            where + " is not 'x, y, z : Fx, Fy, Fz' (a point, "
                                    "a colon, a force; forces are separated by "
                                    "semicolons).");
            const auto x = Utilities::split_string_list(item.substr(0, colon));
            const auto f = Utilities::split_string_list(item.substr(colon + 1));
            MESHTIE_REQUIRE(x.size() == 3 && f.size() == 3,
                            where + " has " + std::to_string(x.size()) +
                              " coordinates and " + std::to_string(f.size()) +
                              " force components; expected 3 and 3 "
                              "('x, y, z : Fx, Fy, Fz').");
            PointForce pf;
            for (unsigned int d = 0; d < 3; ++d)
              {
                char        *end = nullptr;
                const double a   = std::strtod(x[d].c_str(), &end);
                MESHTIE_REQUIRE(!x[d].empty() && *end == '\0' &&
                                  std::isfinite(a),
                                where + ": the coordinate '" + x[d] +
                                  "' is not a finite number.");
                const double b = std::strtod(f[d].c_str(), &end);
                MESHTIE_REQUIRE(!f[d].empty() && *end == '\0' &&
                                  std::isfinite(b),
                                where + ": the force component '" + f[d] +
                                  "' is not a finite number.");
                pf.point[d] = a;
                pf.force[d] = b;
              }
            point_forces.push_back(pf);
          }
        prm.leave_subsection();
        contact.parse_parameters(prm);
        {
          const auto a = Utilities::split_string_list(prm.get("Analysis"));
          statics      = std::count(a.begin(), a.end(), "static") > 0;
          modal        = std::count(a.begin(), a.end(), "modal") > 0;
          for (const std::string kind : {"static", "modal"})
            MESHTIE_REQUIRE(
              std::count(a.begin(), a.end(), kind) <= 1,
              "Entry 'Analysis = " + prm.get("Analysis") + "' names '" + kind +
                "' more than once; a run does each analysis once. Give "
                "'static', 'modal' or 'static, modal'.");
          MESHTIE_REQUIRE(
            statics || modal,
            "Entry 'Analysis' is empty; give 'static', 'modal' or "
            "'static, modal'.");
        }
        modes.parse_parameters(prm);
        solver.parse_parameters(prm);
        if (test_mode)
          solver.progress_interval = 0; // timing-dependent lines
        output.parse_parameters(prm);
        verification.parse_parameters(prm);
        error_estimate.parse_parameters(prm);
        target.parse_parameters(prm);
        resolve_names();
        check();
        map_verification_to_scene();
      }
    catch (const InputError &e)
      {
        const std::string what = e.what();
        if (what.rfind("deck '", 0) == 0)
          throw InputError("in " + what);
        throw InputError(
          "in " +
          std::string(is_abaqus_deck(filename) ? "deck" : "parameter file") +
          " '" + filename + "': " + what);
      }
    catch (const ExceptionBase &e)
      {
        throw InputError(
          "in " +
          std::string(is_abaqus_deck(filename) ? "deck" : "parameter file") +
          " '" + filename +
          "': " + with_origin(message_of(e), filename, origin));
      }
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
