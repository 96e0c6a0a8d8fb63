#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/simulator/parameter_overrides.h>
#include <meshtie/simulator/parameters.h>

#include <cctype>
#include <cstdlib>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <set>
#include <sstream>

namespace meshtie
{
  // ------------------------------------------------------------ Parameters
  namespace
  {
    /**
     * A relative input path (a mesh file, an include) as the working directory has it,
     * else beside the parameter file @p input_file (a job folder holding
     * its deck and meshes runs from anywhere); unchanged if neither exists
     * (the check that follows names it).
     */
    std::string
    resolve_input_path(const std::string &path, const std::string &input_file)
    {
      namespace fs = std::filesystem;
      if (path.empty() || fs::path(path).is_absolute() || std::ifstream(path).good())
        return path;
      const fs::path beside = fs::path(input_file).parent_path() / path;
      if (std::ifstream(beside).good())
        return beside.string();
      return path;
    }
    /**
     * What ParameterHandler lets pass silently: an entry set twice in the same
     * subsection (the last one wins), a subsection opened twice at the same
     * place, an include that includes itself, a byte-order mark. Follows
     * 'include' lines (resolve_input_path(): the working directory, then the
     * including file's folder).
     */
    void
    check_file_structure(const std::string &                                    filename,
                         std::vector<std::string> &                             stack,
                         std::vector<std::string> &                             path,
                         std::map<std::string, std::string> &                   entries,
                         std::map<std::string, std::string> &                   subsections,
                         const std::string *                                    text = nullptr)
    {
      std::ifstream      file;
      std::istringstream given;
      if (text != nullptr)
        given.str(*text);
      else
        file.open(filename);
      std::istream &in = text != nullptr ? static_cast<std::istream &>(given) : file;
      MESHTIE_REQUIRE(in.good(), "cannot open the parameter file '" + filename +
                                   "'. Check its path and permissions.");
      stack.push_back(filename);
      std::string  line, logical;
      unsigned int number = 0, start = 0;
      while (std::getline(in, line))
        {
          ++number;
          if (number == 1 && line.size() >= 3 && line.compare(0, 3, "\xEF\xBB\xBF") == 0)
            throw InputError("'" + filename +
                             "' starts with a UTF-8 byte-order mark, which the parameter "
                             "reader does not accept. Save the file as UTF-8 without BOM.");
          if (logical.empty())
            start = number;
          // comments end a line; a trailing backslash continues it
          const auto hash = line.find('#');
          if (hash != std::string::npos)
            line.erase(hash);
          std::string t = Utilities::trim(line);
          if (!t.empty() && t.back() == '\\')
            {
              logical += t.substr(0, t.size() - 1) + " ";
              continue;
            }
          t       = Utilities::trim(logical + t);
          logical = "";
          if (t.empty())
            continue;
          const std::string where = "'" + filename + "' line " + std::to_string(start);
          std::string       joined;
          for (const auto &p : path)
            joined += "/" + p;
          auto word_is = [&t](const std::string &w) {
            return t.compare(0, w.size(), w) == 0 &&
                   (t.size() == w.size() || std::isspace(static_cast<unsigned char>(t[w.size()])));
          };
          if (word_is("subsection"))
            {
              const std::string name = Utilities::trim(t.substr(10));
              const std::string key  = joined + "/" + name;
              const auto        seen = subsections.find(key);
              if (seen != subsections.end())
                throw InputError(where + ": subsection '" + name + "' is opened a second time "
                                 "at the same place (first at " + seen->second +
                                 "); give each subsection once, with all its entries.");
              subsections[key] = where;
              path.push_back(name);
            }
          else if (t == "end")
            {
              if (!path.empty())
                path.pop_back();
            }
          else if (word_is("set"))
            {
              const auto        eq   = t.find('=');
              const std::string name = Utilities::trim(t.substr(3, eq == std::string::npos ? std::string::npos : eq - 3));
              std::string       norm;
              for (const char c : name)
                if (!std::isspace(static_cast<unsigned char>(c)) || (!norm.empty() && norm.back() != ' '))
                  norm += std::isspace(static_cast<unsigned char>(c)) ? ' ' : c;
              const std::string key  = joined + "/" + norm;
              const auto        seen = entries.find(key);
              if (seen != entries.end())
                throw InputError(where + ": entry '" + norm + "'" +
                                 (joined.empty() ? std::string(" (top level)") :
                                                   " of subsection '" + joined.substr(1) + "'") +
                                 " is set a second time (first at " + seen->second +
                                 "); only the last would count. Remove one of them.");
              entries[key] = where;
            }
          else if (word_is("include"))
            {
              const std::string target = resolve_input_path(Utilities::trim(t.substr(7)), filename);
              for (const auto &f : stack)
                if (f == target)
                  {
                    std::string chain;
                    for (const auto &g : stack)
                      chain += g + " -> ";
                    throw InputError(where + ": 'include " + target +
                                     "' closes a cycle of includes (" + chain + target +
                                     "). Remove the include that leads back.");
                  }
              MESHTIE_REQUIRE(stack.size() < 32,
                              where + ": includes nested more than 32 deep.");
              check_file_structure(target, stack, path, entries, subsections);
            }
        }
      stack.pop_back();
    }


    /** Where a line of the expanded parameter text came from. */
    struct LineOrigin
    {
      std::string  file;
      unsigned int line;
    };

    /**
     * @p text (of the file @p filename) with every 'include' line replaced by
     * the included file's text, recursively, each path resolved as
     * check_file_structure() resolves it (resolve_input_path(): the working
     * directory, then the including file's folder: deal.II's reader looks in
     * the working directory only); @p origin gets every line's file and line,
     * so that the reader's "Line <n>" can be told as the user's file and line.
     * (check_file_structure() has refused cycles and missing files before.)
     */
    std::string
    expand_includes(const std::string &text, const std::string &filename, std::vector<LineOrigin> &origin,
                    const unsigned int depth = 0)
    {
      MESHTIE_REQUIRE(depth < 32, "'" + filename + "': includes nested more than 32 deep.");
      std::istringstream in(text);
      std::string        line, result;
      unsigned int       number = 0;
      while (std::getline(in, line))
        {
          ++number;
          std::string t = line;
          const auto  hash = t.find('#');
          if (hash != std::string::npos)
            t.erase(hash);
          t = Utilities::trim(t);
          if ((t.compare(0, 7, "include") == 0 || t.compare(0, 7, "INCLUDE") == 0) && t.size() > 7 &&
              std::isspace(static_cast<unsigned char>(t[7])))
            {
              const std::string target = resolve_input_path(Utilities::trim(t.substr(7)), filename);
              std::ifstream     file(target, std::ios::binary);
              MESHTIE_REQUIRE(file.good(),
                              "'" + filename + "' line " + std::to_string(number) + ": cannot open the "
                              "included file '" + target + "'.");
              std::ostringstream included;
              included << file.rdbuf();
              result += expand_includes(included.str(), target, origin, depth + 1);
              continue;
            }
          result += line + '\n';
          origin.push_back({filename, number});
        }
      return result;
    }

    /** deal.II's "Line <n> of file <name>" of the expanded text told as the user's file and line. */
    std::string
    with_origin(std::string message, const std::string &name, const std::vector<LineOrigin> &origin)
    {
      const std::string head = "Line <";
      const std::size_t at   = message.find(head);
      if (at == std::string::npos)
        return message;
      const std::size_t close = message.find('>', at);
      const std::string tail  = "> of file <" + name + ">";
      if (close == std::string::npos || message.compare(close, tail.size(), tail) != 0)
        return message;
      unsigned int n = 0;
      try
        {
          n = std::stoul(message.substr(at + head.size(), close - at - head.size()));
        }
      catch (const std::exception &)
        {
          return message;
        }
      if (n == 0 || n > origin.size() || (origin[n - 1].file == name && origin[n - 1].line == n))
        return message;
      return message.substr(0, at) + "Line <" + std::to_string(origin[n - 1].line) + "> of file <" +
             origin[n - 1].file + ">" + message.substr(close + tail.size());
    }
  } // namespace

  void
  Parameters::declare_parameters(ParameterHandler &                           prm,
                                 const std::vector<std::string> &             materials,
                                 const std::vector<std::string> &             bodies,
                                 const std::vector<std::vector<std::string>> &bcs)
  {
    prm.declare_entry("Bodies",
                      "",
                      Patterns::List(Patterns::Anything()),
                      "Names of the bodies (parts) of the assembly; each gets "
                      "a subsection 'Body <name>' with its own mesh, order "
                      "and material. Required.");
    prm.declare_entry("Bodies from file",
                      "",
                      Patterns::Anything(),
                      "A gmsh file of an assembly: every named physical volume "
                      "becomes a body of that name (after those of 'Bodies'), "
                      "reading its own volume of the file ('Source = gmsh', "
                      "'Physical volume = <name>'); 'Body defaults' gives their "
                      "material and order, a 'subsection Body <name>' anything "
                      "else (boundary conditions, Transform).");
    prm.enter_subsection("Body defaults");
    prm.declare_entry("Material",
                      "",
                      Patterns::Anything(),
                      "The material of every body that does not name one (empty: "
                      "the only material if 'Materials' lists one).");
    prm.declare_entry("Polynomial degree",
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
    prm.declare_entry("Analysis",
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
      auto names = Utilities::split_string_list(list);
      std::set<std::string> seen;
      for (const auto &n : names)
        {
          MESHTIE_REQUIRE(!n.empty(), "Entry '" + entry + "' has an empty name.");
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
  Parameters::read(const std::string &filename, ParameterHandler &prm,
                   const std::vector<std::string> &raw_overrides, const std::string *text)
  {
    input_file = filename;
    overrides.clear();
    std::string             parse_text;
    std::vector<LineOrigin> origin;
    try
      {
        // the text, read once: every pass parses it, the output folder copies it
        if (text != nullptr)
          input_text = *text;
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
        {
          std::vector<std::string>           stack, path;
          std::map<std::string, std::string> entries, subsections;
          check_file_structure(filename, stack, path, entries, subsections, &input_text);
        }
        // what the reader parses: the text with its includes in place
        parse_text = expand_includes(input_text, filename, origin);
        const std::vector<ParameterOverride> over = parse_overrides(raw_overrides);
        for (const auto &o : over)
          overrides.push_back(o.text);
        // Pre-scan 1: the names of materials and bodies.
        std::vector<std::string> material_names, body_names;
        std::string              assembly_file, default_material, default_degree;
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
          assembly_file  = resolve_input_path(Utilities::trim(scan.get("Bodies from file")), filename);
          scan.enter_subsection("Body defaults");
          default_material = Utilities::trim(scan.get("Material"));
          default_degree   = Utilities::trim(scan.get("Polynomial degree"));
          scan.leave_subsection();
          if (default_material.empty() && material_names.size() == 1)
            default_material = material_names[0];
        }
        // the named physical volumes of 'Bodies from file', in the order of their tags
        std::vector<std::string> file_bodies;
        if (!assembly_file.empty())
          {
            MESHTIE_REQUIRE(std::ifstream(assembly_file).good(),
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
            MESHTIE_REQUIRE(!by_tag.empty(),
                            "the gmsh file '" + assembly_file + "' of 'Bodies from file' has no "
                            "named physical volumes; name the parts in gmsh "
                            "(Physical Volume(\"bracket\") = {...};) or list the bodies in "
                            "'Bodies' with their own meshes.");
            for (const auto &t : by_tag)
              {
                MESHTIE_REQUIRE(std::find(body_names.begin(), body_names.end(), t.second) ==
                                  body_names.end(),
                                "the body '" + t.second + "' is listed in 'Bodies' and is a "
                                "physical volume of 'Bodies from file' = '" + assembly_file +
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
              scan.declare_entry("Boundary conditions", "", Patterns::Anything());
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
              bc_names[i] = names_of(scan.get("Boundary conditions"),
                                     "Body " + body_names[i] +
                                       "/Boundary conditions");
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
                MESHTIE_REQUIRE(Patterns::Integer(1, 8).match(default_degree),
                                "Subsection Body defaults, entry 'Polynomial degree': '" +
                                  default_degree + "' is not an integer from 1 to 8.");
                prm.set("Polynomial degree", default_degree);
              }
            if (std::find(file_bodies.begin(), file_bodies.end(), b) != file_bodies.end())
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
              std::find(file_bodies.begin(), file_bodies.end(), bp.name) != file_bodies.end();
            prm.leave_subsection();
            if (bp.mesh.source == MeshParameters::Source::gmsh)
              bp.mesh.file_name = resolve_input_path(bp.mesh.file_name, filename);
            bodies.push_back(bp);
          }
        prm.enter_subsection("Loads");
        gravity = parse_tensor(prm.get("Gravity"));
        prm.leave_subsection();
        contact.parse_parameters(prm);
        {
          const auto a = Utilities::split_string_list(prm.get("Analysis"));
          statics      = std::count(a.begin(), a.end(), "static") > 0;
          modal        = std::count(a.begin(), a.end(), "modal") > 0;
          for (const std::string kind : {"static", "modal"})
            MESHTIE_REQUIRE(std::count(a.begin(), a.end(), kind) <= 1,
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
        resolve_names();
        check();
        map_verification_to_scene();
      }
    catch (const InputError &e)
      {
        throw InputError("in parameter file '" + filename + "': " + e.what());
      }
    catch (const ExceptionBase &e)
      {
        throw InputError("in parameter file '" + filename + "': " +
                         with_origin(message_of(e), filename, origin));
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
                const auto it = names.find(n);
                std::string have;
                for (const auto &k : names)
                  have += (have.empty() ? "" : ", ") + k.first;
                MESHTIE_REQUIRE(it != names.end(),
                                "Subsection Contact, entry 'Contact surfaces': body '" +
                                  b.name + "' has no boundary named '" + n + "'; its names are " +
                                  (have.empty() ? std::string("none") : have) + ".");
                contact.surfaces[b.name].push_back(it->second);
              }
          }
    // a name given for a body that does not exist: check() names it
    for (const auto &named : contact.surface_names)
      contact.surfaces[named.first];
    // 'Quantity = reaction' of the scene's only support
    if (target.quantity == TargetAccuracyParameters::Quantity::reaction && target.reaction.empty())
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

  void
  Parameters::check() const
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
          if (a.source != MeshParameters::Source::gmsh || b.source != MeshParameters::Source::gmsh)
            continue;
          std::error_code ec1, ec2;
          const auto      pa = std::filesystem::weakly_canonical(a.file_name, ec1);
          const auto      pb = std::filesystem::weakly_canonical(b.file_name, ec2);
          if (ec1 || ec2 || pa != pb)
            continue;
          MESHTIE_REQUIRE(!a.physical_volume.empty() && !b.physical_volume.empty(),
                          "Bodies '" + bodies[i].name + "' and '" + bodies[j].name +
                            "' are both read from the gmsh file '" + a.file_name +
                            "' and " +
                            (a.physical_volume.empty() && b.physical_volume.empty() ?
                               std::string("neither selects") :
                               "'" + (a.physical_volume.empty() ? bodies[i].name : bodies[j].name) +
                                 "' does not select") +
                            " a 'Physical volume' (subsection Mesh): every cell would be there "
                            "twice. Give each body the physical volume (name or tag) of its part.");
          MESHTIE_REQUIRE(a.physical_volume_tag(bodies[i].name) !=
                            b.physical_volume_tag(bodies[j].name),
                          "Bodies '" + bodies[i].name + "' and '" + bodies[j].name +
                            "' both select the physical volume '" + a.physical_volume +
                            "' of the gmsh file '" + a.file_name +
                            "': every cell of it would be there twice. Give each body its "
                            "own part.");
        }
    verification.check();
    MESHTIE_REQUIRE(verification.effectivity_range.empty() ||
                      ((statics || (modal && error_estimate.modes)) &&
                       error_estimate.method != ErrorEstimateParameters::Method::none),
                    "Subsection Verification: 'Effectivity range' checks the error estimate, "
                    "and this run makes none ('Method = none' in subsection Error estimate, "
                    "or a modal analysis alone with 'Modes = false'). Remove the entry.");
    if (target.enabled())
      {
        const std::string where =
          "Subsection Target accuracy, 'Quantity = " + target.quantity_name() + "': ";
        const bool of_modes = target.quantity == TargetAccuracyParameters::Quantity::frequency;
        MESHTIE_REQUIRE(statics || of_modes,
                        where + "the target mode refines a static analysis for this quantity, "
                                "and this run has none ('Analysis'). Add 'static' to 'Analysis', "
                                "or set 'Quantity = none'.");
        if (of_modes)
          {
            MESHTIE_REQUIRE(modal,
                            where + "a frequency comes from the modal analysis, and this run "
                                    "has none ('Analysis'). Add 'modal' to 'Analysis'.");
            MESHTIE_REQUIRE(error_estimate.modes,
                            where + "the target mode needs the error estimate of the modes, "
                                    "and 'Modes = false' in subsection Error estimate turns it "
                                    "off. Remove that entry.");
            MESHTIE_REQUIRE(target.mode < modes.n_modes,
                            where + "the modal analysis computes " +
                              std::to_string(modes.n_modes) +
                              " modes ('Number of modes' in subsection Modal analysis). Ask "
                              "for at least " + std::to_string(target.mode + 1) + ".");
          }
        MESHTIE_REQUIRE(error_estimate.method != ErrorEstimateParameters::Method::none,
                        where + "the target mode needs the error estimate, and 'Method = none' "
                                "in subsection Error estimate turns it off. Remove that entry.");
        MESHTIE_REQUIRE(verification.refinement_cycles == 1,
                        where + "the target mode chooses its own refinement, and 'Refinement "
                                "cycles' in subsection Verification asks for " +
                          std::to_string(verification.refinement_cycles) +
                          " uniform ones. Remove one of the two.");
        for (const auto &b : bodies)
          MESHTIE_REQUIRE(b.fe_degree < 8,
                          where + "body '" + b.name + "' has 'Polynomial degree' = 8, and the "
                                  "estimate the target mode refines by needs p + 1. Start from a "
                                  "lower degree (the mode raises it where it pays).");
        if (target.quantity == TargetAccuracyParameters::Quantity::probe)
          MESHTIE_REQUIRE(target.probe < output.probe_points.size(),
                          where + "subsection Output has " +
                            std::to_string(output.probe_points.size()) +
                            " 'Probe points'. Name one of them (probe 1 is the first), or add "
                            "the point.");
        if (target.quantity == TargetAccuracyParameters::Quantity::reaction)
          {
            const std::vector<std::string> supports = support_names();
            std::string list;
            for (const auto &n : supports)
              list += (list.empty() ? "" : ", ") + n;
            MESHTIE_REQUIRE(!target.reaction.empty(),
                            where + "name the support, as 'reaction body/condition' (the "
                                    "scene's supports: " +
                              (list.empty() ? std::string("none") : list) + ").");
            MESHTIE_REQUIRE(std::find(supports.begin(), supports.end(), target.reaction) !=
                              supports.end(),
                            where + "there is no support '" + target.reaction +
                              "'; the scene's supports (body/condition of type fixed, "
                              "displacement or normal displacement): " +
                              (list.empty() ? std::string("none") : list) + ".");
          }
      }
    if (error_estimate.method == ErrorEstimateParameters::Method::p_hierarchical)
      {
        MESHTIE_REQUIRE(statics || (modal && error_estimate.modes),
                        "Subsection Error estimate: 'Method = p-hierarchical' estimates the "
                        "error of a static analysis or of the modes, and this run has "
                        "neither (a modal analysis alone with 'Modes = false'). Remove the "
                        "entry, or set 'Modes = true'.");
        for (const auto &b : bodies)
          MESHTIE_REQUIRE(b.fe_degree < 8,
                          "Subsection Error estimate: 'Method = p-hierarchical' solves the "
                          "scene again with every order raised by one, but body '" +
                            b.name + "' has 'Degree' = 8, the highest order. Use "
                            "'Method = automatic' (no estimate then) or a lower degree.");
      }
    for (const auto &list : {contact.pairs, contact.excluded})
      for (const auto &pair : list)
        for (const auto &name : {pair.first, pair.second})
          {
            bool found = false;
            for (const auto &b : bodies)
              found = found || b.name == name;
            MESHTIE_REQUIRE(found,
                            "Subsection Contact: the pair '" + pair.first + ":" +
                              pair.second + "' names the body '" + name +
                              "', which is not in the list 'Bodies'.");
          }
    for (const auto &pm : contact.pair_methods)
      for (const auto &name : {pm.first.first, pm.first.second})
        {
          bool found = false;
          for (const auto &b : bodies)
            found = found || b.name == name;
          MESHTIE_REQUIRE(found,
                          "Subsection Contact, entry 'Pair tie methods': the pair '" +
                            pm.first.first + ":" + pm.first.second + "' names the body '" +
                            name + "', which is not in the list 'Bodies'.");
        }
    if (gravity.norm() > 0)
      for (const auto &b : bodies)
        MESHTIE_REQUIRE(material_of(b).density > 0,
                        "Subsection Loads: 'Gravity' is set, but material '" + b.material +
                          "' of body '" + b.name +
                          "' has no 'Density' (0), so gravity would load it with nothing. Set "
                          "'Density' in subsection 'Material " + b.material + "'.");
    if (modal)
      for (const auto &m : materials)
        MESHTIE_REQUIRE(m.density > 0,
                        "Material '" + m.name + "': 'Density' is " + std::to_string(m.density) +
                          ", but a modal analysis needs a positive density. Set "
                          "'Density' in subsection 'Material " + m.name + "'.");
    MESHTIE_REQUIRE(solver.type != SolverParameters::Type::matrix_free ||
                      solver.preconditioner != SolverParameters::Preconditioner::stiffness,
                    "Subsection Solver: 'Type = matrix-free' stores no stiffness matrix, "
                    "so ML's AMG cannot be built on it ('Preconditioner = stiffness "
                    "matrix'). Set 'Preconditioner = low-order refined' or 'automatic', "
                    "or 'Type = AMG-CG'.");
    MESHTIE_REQUIRE(solver.preconditioner != SolverParameters::Preconditioner::p_multigrid ||
                      solver.type == SolverParameters::Type::matrix_free ||
                      solver.type == SolverParameters::Type::automatic,
                    "Subsection Solver: 'Preconditioner = p-multigrid' smooths on the "
                    "matrix-free operator, so it needs 'Type = matrix-free' or "
                    "'automatic' (found 'Type = " +
                      std::string(solver.type == SolverParameters::Type::direct ? "direct" :
                                                                                  "AMG-CG") +
                      "'). Use 'Preconditioner = low-order refined' or 'automatic' otherwise.");
    // the static solver's choice and tolerance act on the static solve only
    // (the eigen-solver's inner solve and tolerance are in 'Modal analysis')
    MESHTIE_REQUIRE(statics || solver.type == SolverParameters::Type::automatic,
                    std::string("Subsection Solver: 'Type = ") +
                      (solver.type == SolverParameters::Type::direct      ? "direct" :
                       solver.type == SolverParameters::Type::amg_cg      ? "AMG-CG" :
                                                                            "matrix-free") +
                      "' chooses the solver of the static analysis, and this run has none "
                      "('Analysis = modal'). Remove the entry; the eigen-solver's inner "
                      "solve is 'Inner solver' in subsection Modal analysis.");
    MESHTIE_REQUIRE(statics || solver.automatic_tolerance,
                    "Subsection Solver: 'Tolerance = " + num(solver.tolerance) +
                      "' is the tolerance of the static solve, and this run has none "
                      "('Analysis = modal'). Remove the entry; the eigen-solver's is "
                      "'Tolerance' in subsection Modal analysis.");
    {
      // the smoother's entries act on the p-multigrid of a matrix-free solve
      const bool static_pmg =
        statics &&
        (solver.type == SolverParameters::Type::matrix_free ||
         solver.type == SolverParameters::Type::automatic) &&
        (solver.preconditioner == SolverParameters::Preconditioner::p_multigrid ||
         solver.preconditioner == SolverParameters::Preconditioner::automatic);
      const bool modal_pmg =
        modal && (modes.inner_solver == "matrix-free" || modes.inner_solver == "auto");
      const bool explicit_smoother =
        solver.multigrid_smoother != SolverParameters::Smoother::automatic ||
        solver.smoother_degree > 0;
      MESHTIE_REQUIRE(!explicit_smoother || static_pmg || modal_pmg,
                      std::string("Subsection Solver: '") +
                        (solver.smoother_degree > 0 ? "Multigrid smoother degree" :
                                                      "Multigrid smoother") +
                        "' sets the smoother of the p-multigrid preconditioner of the "
                        "matrix-free solver, which this run does not use (" +
                        (!statics && !modal_pmg ?
                           std::string("the modal inner solver is '") + modes.inner_solver + "'" :
                         solver.type == SolverParameters::Type::direct ? "'Type = direct'" :
                         solver.type == SolverParameters::Type::amg_cg ? "'Type = AMG-CG'" :
                                                                         "'Preconditioner' is not p-multigrid") +
                        "). Remove the entry, or set 'Type = matrix-free' (or automatic) and "
                        "'Preconditioner = p-multigrid' (or automatic).");
    }
    for (const auto &b : bodies)
      if (material_of(b).mixed())
        {
          const std::string what =
            solver.type == SolverParameters::Type::matrix_free ? "'Type = matrix-free'" :
            modal && modes.inner_solver == "matrix-free" ?
                                                                 "'Inner solver = matrix-free' (subsection 'Modal analysis')" :
            solver.preconditioner == SolverParameters::Preconditioner::p_multigrid ?
                                                                 "'Preconditioner = p-multigrid'" :
            verification.compare_matrix_free ?
              "'Compare matrix-free operator' (subsection Verification)" :
              "";
          MESHTIE_REQUIRE(what.empty(),
                          "Material '" + b.material + "' of body '" + b.name +
                            "' uses the mixed u-p formulation (" +
                            (material_of(b).formulation == MaterialParameters::Formulation::mixed ?
                               std::string("'Formulation = mixed'") :
                               "nu = " + num(material_of(b).poissons_ratio) +
                                 " > 0.49 with 'Formulation = automatic'") +
                            "), which the matrix-free operator does not have, and the run "
                            "asks for " + what + ". Set 'Type = automatic' (or AMG-CG, or "
                            "direct) and 'Preconditioner = automatic' in subsection Solver" +
                            (modal ? std::string(", 'Inner solver = auto' (or direct, or "
                                                 "AMG-CG) for the modes,") :
                                     std::string()) +
                            " and leave 'Compare matrix-free operator' off, or set 'Formulation = "
                            "displacement' in subsection 'Material " + b.material +
                            "' (which locks and is badly conditioned as nu approaches 0.5).");
        }
    MESHTIE_REQUIRE(!modal || modes.method != "LOBPCG" || modes.inner_solver != "direct",
                    "Subsection 'Modal analysis': 'Eigen-solver = LOBPCG' iterates with a "
                    "preconditioner of K - sigma M, and 'Inner solver = direct' gives none. "
                    "Set 'Inner solver = matrix-free' or 'AMG-CG' (or 'auto' above 3e5 DoFs), "
                    "or 'Eigen-solver = Krylov-Schur'.");
    MESHTIE_REQUIRE(!modal || verification.refinement_cycles == 1,
                    "Subsection Verification: 'Refinement cycles' above 1 is only "
                    "available for 'Analysis = static' (without 'modal').");
    for (const auto &surface : contact.surfaces)
      {
        bool found = false;
        for (const auto &b : bodies)
          found = found || b.name == surface.first;
        MESHTIE_REQUIRE(found,
                        "Subsection Contact, entry 'Contact surfaces' names the body '" +
                          surface.first + "', which is not in the list 'Bodies'.");
      }
    MESHTIE_REQUIRE(!contact.slave_as_listed || !contact.pairs.empty(),
                    "Subsection Contact: 'Slave side = first listed' needs the "
                    "pairs in 'Tie pairs'.");
    MESHTIE_REQUIRE(verification.probe_stress_references.empty() ||
                      verification.probe_stress_references.size() == output.probe_points.size(),
                    "Subsection Verification: 'Reference probe stresses' has " +
                      std::to_string(verification.probe_stress_references.size()) +
                      " tensors but subsection Output has " +
                      std::to_string(output.probe_points.size()) +
                      " 'Probe points'; give one tensor per probe point.");
    MESHTIE_REQUIRE(verification.probe_references.empty() ||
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
        MESHTIE_REQUIRE(found,
                        "Subsection Verification, entry 'Frame': '" + verification.frame +
                          "' is not a body; expected empty (scene coordinates) or one "
                          "of: " + known + ".");
      }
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
        const Tensor<2, 3> turned = rot * static_cast<Tensor<2, 3>>(s) * transpose(rot);
        s                         = symmetrize(turned);
      }
  }
} // namespace meshtie
