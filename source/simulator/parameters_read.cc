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

// Parameters::read(): the text read once, its structure checked and its
// includes put in place, a CalculiX/Abaqus deck translated, the pre-scans
// for the named lists, the declarations, the strict parse with the command
// line's overrides, every subsection parsed, then the checks.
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

  namespace
  {
    /** The whole file @p filename, as bytes. */
    std::string
    read_whole_file(const std::string &filename)
    {
      std::ifstream in(filename, std::ios::binary);
      MESHTIE_REQUIRE(in.good(),
                      "cannot open the parameter file '" + filename +
                        "'. Check its path and permissions.");
      std::ostringstream all;
      all << in.rdbuf();
      return all.str();
    }

    /** A pre-scan: @p scan's few entries from @p text, the rest skipped. */
    void
    parse_scan(ParameterHandler                     &scan,
               const std::string                    &text,
               const std::string                    &filename,
               const std::vector<ParameterOverride> &over)
    {
      {
        std::istringstream in(text);
        scan.parse_input(in, filename, "", true);
      }
      apply_overrides(scan, over, false);
    }

    /** What the pre-scans find: the names that declare the subsections. */
    struct SceneNames
    {
      std::vector<std::string> materials, bodies;
      /** The bodies that are physical volumes of 'Bodies from file'. */
      std::vector<std::string>              file_bodies;
      std::vector<std::vector<std::string>> boundary_conditions;
      std::string assembly_file, default_material, default_degree;

      bool
      from_file(const std::string &body) const
      {
        return std::find(file_bodies.begin(), file_bodies.end(), body) !=
               file_bodies.end();
      }
    };

    /** Pre-scan 1: the names of materials and bodies, the body defaults. */
    SceneNames
    scan_body_names(const std::string                    &text,
                    const std::string                    &filename,
                    const std::vector<ParameterOverride> &over)
    {
      SceneNames       names;
      ParameterHandler scan;
      scan.declare_entry("Bodies", "", Patterns::Anything());
      scan.declare_entry("Bodies from file", "", Patterns::Anything());
      scan.declare_entry("Materials", "", Patterns::Anything());
      scan.enter_subsection("Body defaults");
      scan.declare_entry("Material", "", Patterns::Anything());
      scan.declare_entry("Polynomial degree", "", Patterns::Anything());
      scan.leave_subsection();
      parse_scan(scan, text, filename, over);
      names.bodies    = names_of(scan.get("Bodies"), "Bodies");
      names.materials = names_of(scan.get("Materials"), "Materials");
      names.assembly_file =
        resolve_input_path(Utilities::trim(scan.get("Bodies from file")),
                           filename);
      scan.enter_subsection("Body defaults");
      names.default_material = Utilities::trim(scan.get("Material"));
      names.default_degree   = Utilities::trim(scan.get("Polynomial degree"));
      scan.leave_subsection();
      if (names.default_material.empty() && names.materials.size() == 1)
        names.default_material = names.materials[0];
      return names;
    }

    /** The named physical volumes of 'Bodies from file', in the order of
     * their tags, added to the bodies. */
    void
    add_file_bodies(SceneNames &names)
    {
      const std::string &file = names.assembly_file;
      MESHTIE_REQUIRE(
        std::ifstream(file).good(),
        "cannot open the gmsh file '" + file +
          "' of the top-level entry 'Bodies from file'. Check the path "
          "(a relative one starts at the directory meshtie runs in, then "
          "at the parameter file's folder).");
      MeshParameters m;
      m.file_name = file;
      std::vector<std::pair<int, std::string>> by_tag;
      for (const auto &n : m.gmsh_physical_names(3))
        by_tag.emplace_back(n.second, n.first);
      std::sort(by_tag.begin(), by_tag.end());
      MESHTIE_REQUIRE(
        !by_tag.empty(),
        "the gmsh file '" + file +
          "' of 'Bodies from file' has no "
          "named physical volumes; name the parts in gmsh "
          "(Physical Volume(\"bracket\") = {...};) or list the bodies in "
          "'Bodies' with their own meshes.");
      for (const auto &t : by_tag)
        {
          MESHTIE_REQUIRE(
            std::find(names.bodies.begin(), names.bodies.end(), t.second) ==
              names.bodies.end(),
            "the body '" + t.second +
              "' is listed in 'Bodies' and is a "
              "physical volume of 'Bodies from file' = '" +
              file + "'; remove it from 'Bodies' (its subsection 'Body " +
              t.second + "' still applies).");
          names.bodies.push_back(t.second);
          names.file_bodies.push_back(t.second);
        }
    }

    /** Pre-scan 2: the names of each body's boundary conditions. */
    void
    scan_boundary_conditions(SceneNames                           &names,
                             const std::string                    &text,
                             const std::string                    &filename,
                             const std::vector<ParameterOverride> &over)
    {
      names.boundary_conditions.resize(names.bodies.size());
      ParameterHandler scan;
      for (const auto &b : names.bodies)
        {
          scan.enter_subsection("Body " + b);
          scan.declare_entry("Boundary conditions", "", Patterns::Anything());
          scan.leave_subsection();
        }
      parse_scan(scan, text, filename, over);
      for (unsigned int i = 0; i < names.bodies.size(); ++i)
        {
          scan.enter_subsection("Body " + names.bodies[i]);
          names.boundary_conditions[i] =
            names_of(scan.get("Boundary conditions"),
                     "Body " + names.bodies[i] + "/Boundary conditions");
          scan.leave_subsection();
        }
    }

    /** The pre-scans: every name the declarations need. */
    SceneNames
    scan_names(const std::string                    &text,
               const std::string                    &filename,
               const std::vector<ParameterOverride> &over)
    {
      SceneNames names = scan_body_names(text, filename, over);
      if (!names.assembly_file.empty())
        add_file_bodies(names);
      MESHTIE_REQUIRE(!names.bodies.empty(),
                      "the top-level entry 'Bodies' is empty or missing. "
                      "Name at least one body, e.g. 'set Bodies = beam', "
                      "and describe it in 'subsection Body beam'.");
      scan_boundary_conditions(names, text, filename, over);
      return names;
    }

    /** The body defaults and a file body's mesh, before the file's own
     * values. */
    void
    set_body_defaults(ParameterHandler &prm, const SceneNames &names)
    {
      for (const auto &b : names.bodies)
        {
          prm.enter_subsection("Body " + b);
          if (!names.default_material.empty())
            prm.set("Material", names.default_material);
          if (!names.default_degree.empty())
            {
              MESHTIE_REQUIRE(
                Patterns::Integer(1, 8).match(names.default_degree),
                "Subsection Body defaults, entry 'Polynomial degree': '" +
                  names.default_degree + "' is not an integer from 1 to 8.");
              prm.set("Polynomial degree", names.default_degree);
            }
          if (names.from_file(b))
            {
              prm.enter_subsection("Mesh");
              prm.set("Source", "gmsh");
              prm.set("File name", names.assembly_file);
              prm.set("Physical volume", b);
              prm.leave_subsection();
            }
          prm.leave_subsection();
        }
    }

    /** 'Point forces' of subsection Loads: 'x, y, z : Fx, Fy, Fz; ...'. */
    std::vector<PointForce>
    parse_point_forces(const std::string &list)
    {
      std::vector<PointForce> point_forces;
      for (const auto &item : Utilities::split_string_list(list, ';'))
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
              MESHTIE_REQUIRE(!x[d].empty() && *end == '\0' && std::isfinite(a),
                              where + ": the coordinate '" + x[d] +
                                "' is not a finite number.");
              const double b = std::strtod(f[d].c_str(), &end);
              MESHTIE_REQUIRE(!f[d].empty() && *end == '\0' && std::isfinite(b),
                              where + ": the force component '" + f[d] +
                                "' is not a finite number.");
              pf.point[d] = a;
              pf.force[d] = b;
            }
          point_forces.push_back(pf);
        }
      return point_forces;
    }
  } // namespace

  void
  Parameters::translate_deck(const std::string                    &filename,
                             const std::vector<ParameterOverride> &over,
                             std::string                          &parse_text,
                             std::vector<LineOrigin>              &origin)
  {
    // Pre-scan 0: a CalculiX/Abaqus deck, translated and read first
    {
      ParameterHandler scan;
      scan.declare_entry("Input deck", "", Patterns::Anything());
      parse_scan(scan, parse_text, filename, over);
      const std::string deck = Utilities::trim(scan.get("Input deck"));
      deck_file = deck.empty() ? "" : resolve_input_path(deck, filename);
    }
    if (deck_file.empty())
      return;
    const DeckTranslation t = translate_abaqus_deck(deck_file, "@DECK_MESH@");
    const std::string     mesh_file = write_temporary_file(t.mesh, ".msh");
    const std::string     marker    = "@DECK_MESH@";
    const auto            at        = t.parameters.find(marker);
    std::string           run_text  = t.parameters;
    deck_parameters                 = t.parameters;
    run_text.replace(at, marker.size(), mesh_file);
    deck_parameters.replace(at, marker.size(), "deck.msh");
    deck_mesh  = t.mesh;
    deck_notes = t.notes;
    std::vector<LineOrigin> deck_origin;
    for (unsigned int l = 0,
                      n = std::count(run_text.begin(), run_text.end(), '\n');
         l < n;
         ++l)
      deck_origin.push_back(
        {"the translation of deck '" + deck_file + "'", l + 1});
    origin.insert(origin.begin(), deck_origin.begin(), deck_origin.end());
    parse_text = run_text + parse_text;
  }

  void
  Parameters::parse_sections(ParameterHandler               &prm,
                             const std::vector<std::string> &material_names,
                             const std::vector<std::string> &body_names,
                             const std::vector<std::string> &file_bodies,
                             const std::string              &filename)
  {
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
          bp.mesh.file_name = resolve_input_path(bp.mesh.file_name, filename);
        bodies.push_back(bp);
      }
    prm.enter_subsection("Loads");
    gravity      = parse_tensor(prm.get("Gravity"));
    point_forces = parse_point_forces(prm.get("Point forces"));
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
      MESHTIE_REQUIRE(statics || modal,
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
  }

  void
  Parameters::read(const std::string              &filename,
                   ParameterHandler               &prm,
                   const std::vector<std::string> &raw_overrides,
                   const std::string              *text)
  {
    input_file = filename;
    overrides.clear();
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
          input_text = read_whole_file(filename);
        check_file_structure(filename, input_text);
        // what the reader parses: the text with its includes in place
        std::string parse_text = expand_includes(input_text, filename, origin);
        const std::vector<ParameterOverride> over =
          parse_overrides(raw_overrides);
        for (const auto &o : over)
          overrides.push_back(o.text);
        translate_deck(filename, over, parse_text, origin);
        const SceneNames names = scan_names(parse_text, filename, over);
        declare_parameters(prm,
                           names.materials,
                           names.bodies,
                           names.boundary_conditions);
        set_body_defaults(prm, names);
        {
          std::istringstream in(parse_text);
          prm.parse_input(in, filename, "", false);
          prm.assert_that_entries_have_been_set();
        }
        apply_overrides(prm, over, true);
        parse_sections(
          prm, names.materials, names.bodies, names.file_bodies, filename);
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
} // namespace meshtie
