// The translated deck written out: the bodies' gmsh file (format 2.2, one
// physical volume per body, one physical surface per face group) and the
// parameter text that runs it.
#include <algorithm>
#include <iomanip>
#include <sstream>
#include <string>

#include "abaqus_deck_model.h"

namespace meshtie
{
  namespace abaqus
  {
    /** The gmsh file: every body with its own copy of the nodes it shares
     * with another (deal.II reads the whole file at once, and a face between
     * two volumes that share its nodes is an inner face with no boundary id).
     */
    std::string
    Deck::write_mesh()
    {
      const unsigned int n_bodies = body_names.size();
      users.clear();
      for (const auto &e : elements)
        for (const long n : e.nodes)
          users[n].insert(e.body);
      std::map<std::pair<int, long>, unsigned int>
                   number; // (body, node); body -1: one user
      unsigned int n_written = 0;
      for (const long n : node_order)
        {
          const auto it = users.find(n);
          if (it == users.end())
            continue;
          if (it->second.size() == 1)
            number[{-1, n}] = ++n_written;
          else
            for (const int b : it->second)
              number[{b, n}] = ++n_written;
        }
      const auto node_number = [&](const int body, const long n) {
        const auto it = number.find({-1, n});
        return it != number.end() ? it->second : number.at({body, n});
      };
      std::ostringstream msh;
      msh << std::setprecision(17);
      msh << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n"
          << n_bodies + group.size() << '\n';
      for (unsigned int g = 0; g < group.size(); ++g)
        msh << "2 " << g + 1 << " \"" << group[g].name << "\"\n";
      for (unsigned int b = 0; b < n_bodies; ++b)
        msh << "3 " << b + 1 << " \"" << body_names[b] << "\"\n";
      msh << "$EndPhysicalNames\n$Nodes\n" << n_written << '\n';
      for (const long n : node_order)
        {
          const auto it = users.find(n);
          if (it == users.end())
            continue;
          const Point3 &x = nodes.at(n);
          for (const int b :
               it->second.size() == 1 ? std::set<int>{-1} : it->second)
            msh << number.at({b, n}) << ' ' << fmt3(x, " ") << '\n';
        }
      unsigned int n_faces = 0;
      for (const auto &g : group)
        for (const auto &k : g.faces)
          n_faces += boundary_faces.at(k).size();
      msh << "$EndNodes\n$Elements\n" << n_faces + elements.size() << '\n';
      unsigned int tag = 0;
      for (unsigned int g = 0; g < group.size(); ++g)
        for (const auto &k : group[g].faces)
          for (const Face &f : boundary_faces.at(k))
            {
              msh << ++tag << " 3 2 " << g + 1 << ' ' << g + 1;
              for (unsigned int i = 0; i < 4; ++i)
                msh << ' '
                    << node_number(
                         f.body,
                         elements[f.element].nodes[abaqus_faces[f.face][i]]);
              msh << '\n';
            }
      body_orders.assign(n_bodies, {});
      for (const auto &e : elements)
        {
          body_orders[e.body].insert(e.n_nodes);
          msh << ++tag << ' '
              << (e.n_nodes == 8  ? 5 :
                  e.n_nodes == 20 ? 17 :
                                    12)
              << " 2 " << e.body + 1 << ' ' << e.body + 1;
          for (unsigned int i = 0; i < 8; ++i)
            msh << ' ' << node_number(e.body, e.nodes[i]);
          if (e.n_nodes >= 20)
            for (const auto &ge : gmsh_hex_edges)
              for (unsigned int k = 0; k < 12; ++k)
                if ((abaqus_edges[k][0] == ge[0] &&
                     abaqus_edges[k][1] == ge[1]) ||
                    (abaqus_edges[k][0] == ge[1] &&
                     abaqus_edges[k][1] == ge[0]))
                  msh << ' ' << node_number(e.body, e.nodes[8 + k]);
          if (e.n_nodes == 27)
            {
              for (const auto &gf : gmsh_hex_faces)
                for (unsigned int f = 0; f < 6; ++f)
                  if (std::is_permutation(gf, gf + 4, abaqus_faces[f]))
                    msh << ' ' << node_number(e.body, e.face_centre[f]);
              msh << ' ' << node_number(e.body, e.nodes[26]);
            }
          msh << '\n';
        }
      msh << "$EndElements\n";
      return msh.str();
    }

    /** Body @p b's subsection: material, order (where the bodies' @p orders
     * differ), body force, supports and loads. */
    void
    Deck::write_body(const unsigned int            b,
                     const std::set<unsigned int> &orders,
                     std::ostream                 &prm) const
    {
      std::string material;
      for (const auto &m : materials)
        if (upper(m.name) == upper(sections[body_section[b]].material))
          material = m.name;
      prm << "subsection Body " << body_names[b]
          << "\n  set Material = " << material << '\n';
      if (orders.size() > 1)
        prm << "  set Polynomial degree = "
            << (*body_orders[b].rbegin() == 8 ? 1 : 2) << '\n';
      if (body_gravity.count(b))
        {
          Point3 f   = body_gravity.at(b);
          double rho = 0;
          for (const auto &m : materials)
            if (m.name == material)
              rho = m.rho;
          for (auto &x : f)
            x *= rho;
          prm << "  set Body force = " << fmt3(f, "; ") << '\n';
        }
      std::ostringstream       bcs;
      std::vector<std::string> names;
      const auto               has_faces = [&](const unsigned int g) {
        return bodies_of(g).count(b) > 0;
      };
      for (const auto &s : supports)
        if (has_faces(s.group))
          {
            names.push_back(group[s.group].name);
            const bool all = s.fixed[0] && s.fixed[1] && s.fixed[2];
            const bool zero =
              s.value[0] == 0 && s.value[1] == 0 && s.value[2] == 0;
            bcs << "  subsection Boundary condition " << group[s.group].name
                << '\n';
            if (all && zero)
              bcs << "    set Type = fixed\n";
            else
              {
                bcs << "    set Type = displacement\n    set Components = ";
                std::string c;
                for (unsigned int d = 0; d < 3; ++d)
                  if (s.fixed[d])
                    c += (c.empty() ? "" : ", ") + std::string(1, "xyz"[d]);
                bcs << c << "\n    set Displacement = " << fmt(s.value[0])
                    << "; " << fmt(s.value[1]) << "; " << fmt(s.value[2])
                    << '\n';
              }
            bcs << "    set Boundary ids = " << group[s.group].name
                << "\n  end\n";
          }
      for (const auto &f : forces)
        if (f.body == static_cast<int>(b))
          {
            names.push_back(group[f.group].name);
            bcs << "  subsection Boundary condition " << group[f.group].name
                << "\n    set Type = force\n    set Force = "
                << fmt3(f.total, ", ")
                << "\n    set Boundary ids = " << group[f.group].name
                << "\n  end\n";
          }
      for (const auto &p : pressure_groups)
        if (has_faces(p.first))
          {
            names.push_back(group[p.first].name);
            bcs << "  subsection Boundary condition " << group[p.first].name
                << "\n    set Type = pressure\n    set Pressure = "
                << fmt(p.second)
                << "\n    set Boundary ids = " << group[p.first].name
                << "\n  end\n";
          }
      if (!names.empty())
        {
          prm << "  set Boundary conditions = ";
          for (unsigned int i = 0; i < names.size(); ++i)
            prm << (i ? ", " : "") << names[i];
          prm << '\n' << bcs.str();
        }
      prm << "end\n";
    }

    /** The tie pairs (the deck's slave side first) and contact surfaces. */
    void
    Deck::write_contact(std::ostream &prm) const
    {
      prm << "subsection Contact\n  set Automatic detection = false\n";
      if (!pairs.empty())
        prm
          << "  # the slave side of each *TIE as the deck gives it (its slave surface first)\n"
             "  set Slave side = first listed\n";
      if (!pairs.empty())
        {
          prm << "  set Tie pairs = ";
          bool first = true;
          for (const auto &p : pairs)
            {
              prm << (first ? "" : ", ") << body_names[p.first] << ':'
                  << body_names[p.second];
              first = false;
            }
          prm << "\n  set Contact surfaces = ";
          first = true;
          for (const auto &c : contact_groups)
            {
              prm << (first ? "" : "; ") << body_names[c.first] << ": ";
              bool first_name = true;
              for (const unsigned int g : c.second)
                if (bodies_of(g).count(c.first))
                  {
                    prm << (first_name ? "" : ", ") << group[g].name;
                    first_name = false;
                  }
              first = false;
            }
          prm << '\n';
        }
      prm << "end\n";
    }

    std::string
    Deck::write_parameters(const std::string &mesh_name)
    {
      const unsigned int n_bodies = body_names.size();
      for (unsigned int b = 0; b < n_bodies; ++b)
        MESHTIE_REQUIRE(
          body_orders[b].size() == 1 || (body_orders[b].count(8) == 0),
          "deck '" + shown + "': body " + body_names[b] +
            " mixes linear (C3D8) and quadratic (C3D20, C3D27) elements; meshtie gives "
            "a body one order. Put them in separate *SOLID SECTIONs.");
      bool         statics = false, modal = false;
      unsigned int n_modes = 0;
      for (const auto &s : steps)
        if (s.kind == "STATIC")
          {
            MESHTIE_REQUIRE(!statics,
                            s.where.text() +
                              ": a second *STATIC step; meshtie runs one "
                              "static analysis (and one modal) per deck.");
            statics = true;
          }
        else
          {
            MESHTIE_REQUIRE(!modal,
                            s.where.text() +
                              ": a second *FREQUENCY step; meshtie runs one "
                              "modal analysis (and one static) per deck.");
            modal   = true;
            n_modes = s.n_modes;
          }
      std::ostringstream prm;
      prm << "# meshtie's translation of the CalculiX/Abaqus deck '" << file
          << "':\n# " << users.size() << " nodes, " << elements.size()
          << " elements, " << n_bodies << " bodies, " << ties.size()
          << " *TIE.\n";
      for (const auto &n : notes)
        prm << "# " << n << '\n';
      prm << "set Analysis = " << (statics ? "static" : "")
          << (statics && modal ? ", " : "") << (modal ? "modal" : "") << '\n';
      prm << "set Bodies from file = " << mesh_name << '\n';
      std::vector<std::string> used_materials;
      for (const auto &s : sections)
        for (const auto &m : materials)
          if (upper(m.name) == upper(s.material) &&
              std::find(used_materials.begin(), used_materials.end(), m.name) ==
                used_materials.end())
            used_materials.push_back(m.name);
      prm << "set Materials = ";
      for (unsigned int i = 0; i < used_materials.size(); ++i)
        prm << (i ? ", " : "") << used_materials[i];
      prm << '\n';
      for (const auto &m : materials)
        if (std::find(used_materials.begin(), used_materials.end(), m.name) !=
            used_materials.end())
          {
            MESHTIE_REQUIRE(m.has_elastic,
                            m.where.text() + ": the material " + m.name +
                              " has no *ELASTIC (E, nu).");
            MESHTIE_REQUIRE(
              m.has_density || !modal,
              m.where.text() + ": the material " + m.name +
                " has no *DENSITY, which the *FREQUENCY step needs.");
            prm << "subsection Material " << m.name
                << "\n  set Young's modulus = " << fmt(m.E)
                << "\n  set Poisson's ratio = " << fmt(m.nu) << '\n';
            if (m.has_density)
              prm << "  set Density = " << fmt(m.rho) << '\n';
            prm << "end\n";
          }
      std::set<unsigned int> orders;
      for (const auto &o : body_orders)
        orders.insert(*o.rbegin() == 8 ? 1 : 2);
      if (orders.size() == 1)
        prm << "subsection Body defaults\n  set Polynomial degree = "
            << *orders.begin() << "\nend\n";
      for (unsigned int b = 0; b < n_bodies; ++b)
        write_body(b, orders, prm);
      if (gravity != Point3{{0, 0, 0}} || !point_forces.empty())
        {
          prm << "subsection Loads\n";
          if (gravity != Point3{{0, 0, 0}})
            prm << "  set Gravity = " << fmt3(gravity, ", ") << '\n';
          if (!point_forces.empty())
            {
              prm << "  set Point forces = ";
              for (std::size_t k = 0; k < point_forces.size(); ++k)
                prm << (k ? "; " : "") << fmt3(point_forces[k].first, ", ")
                    << " : " << fmt3(point_forces[k].second, ", ");
              prm << '\n';
            }
          prm << "end\n";
        }
      write_contact(prm);
      if (modal)
        prm << "subsection Modal analysis\n  set Number of modes = " << n_modes
            << "\nend\n";
      prm << "subsection Output\n  set Directory = "
          << std::filesystem::path(file).stem().string() << "-results\n";
      // the *NODE PRINT nodes as probes (up to 100; a whole-model set is no
      // probe list)
      if (!print_nodes.empty() && print_nodes.size() <= 100 && statics)
        {
          prm << "  # the nodes of *NODE PRINT\n  set Probe points = ";
          for (unsigned int i = 0; i < print_nodes.size(); ++i)
            prm << (i ? "; " : "") << fmt3(nodes.at(print_nodes[i]), ", ");
          prm << '\n';
          notes.push_back(
            "Note: the " + std::to_string(print_nodes.size()) +
            " nodes of *NODE PRINT are probes: their displacement and stress "
            "are in the log and summary.json ('probes'; a parameter file's own 'Probe points' replace them).");
        }
      else if (print_nodes.size() > 100 && statics)
        notes.push_back(
          "Note: *NODE PRINT asks for " + std::to_string(print_nodes.size()) +
          " nodes; meshtie makes probes of up to 100 (the graphics hold every "
          "node's displacement).");
      prm << "end\n";
      return prm.str();
    }

    DeckTranslation
    Deck::translate(const std::string &mesh_name)
    {
      make_bodies();
      collect_ties();
      collect_supports();
      collect_forces();
      collect_pressures();
      collect_gravity();
      DeckTranslation out;
      out.mesh       = write_mesh();
      out.parameters = write_parameters(mesh_name);
      out.notes      = notes;
      std::stable_sort(out.notes.begin(),
                       out.notes.end(),
                       [](const std::string &a, const std::string &b) {
                         return a.rfind("Warning", 0) == 0 &&
                                b.rfind("Warning", 0) != 0;
                       });
      out.n_nodes    = users.size();
      out.n_elements = elements.size();
      out.n_bodies   = body_names.size();
      out.n_ties     = ties.size();
      return out;
    }
  } // namespace abaqus

  bool
  is_abaqus_deck(const std::string &file_name)
  {
    return file_name.size() > 4 &&
           abaqus::upper(file_name.substr(file_name.size() - 4)) == ".INP";
  }

  DeckTranslation
  translate_abaqus_deck(const std::string &file_name,
                        const std::string &mesh_name)
  {
    abaqus::Deck deck(file_name);
    deck.read();
    return deck.translate(mesh_name);
  }
} // namespace meshtie
