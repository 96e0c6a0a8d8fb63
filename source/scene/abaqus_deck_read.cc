// The CalculiX/Abaqus deck read card by card (the mesh cards in
// abaqus_deck_mesh.cc): materials, sections, ties, supports, loads and steps;
// every fault an InputError naming the file and line.
#include <algorithm>
#include <cmath>
#include <string>

#include "abaqus_deck_model.h"

namespace meshtie
{
  namespace abaqus
  {
    /** *MATERIAL: a new material, whose property cards follow. */
    void
    Deck::read_material(const Card &c)
    {
      c.allow({"NAME"});
      Material m;
      m.name  = c.required("NAME");
      m.where = c.where;
      for (const auto &o : materials)
        MESHTIE_REQUIRE(upper(o.name) != upper(m.name),
                        c.where.text() + ": the material " + m.name +
                          " is defined twice.");
      materials.push_back(m);
      current_material = &materials.back();
    }

    /** *ELASTIC (isotropic E, nu) or *DENSITY of the material being defined. */
    void
    Deck::read_property(const Card &c)
    {
      const std::string &k = c.keyword;
      MESHTIE_REQUIRE(current_material != nullptr,
                      c.where.text() + ": *" + k +
                        " must follow a *MATERIAL (and its other "
                        "property keywords).");
      if (k == "ELASTIC")
        {
          c.allow({"TYPE"});
          MESHTIE_REQUIRE(!c.has("TYPE") || upper(c.get("TYPE")) == "ISO" ||
                            upper(c.get("TYPE")) == "ISOTROPIC",
                          c.where.text() + ": *ELASTIC, TYPE=" + c.get("TYPE") +
                            ": meshtie's materials are isotropic (TYPE=ISO).");
        }
      else
        c.allow({});
      MESHTIE_REQUIRE(c.data.size() == 1,
                      c.where.text() + ": *" + k + " of material " +
                        current_material->name + " has " +
                        std::to_string(c.data.size()) +
                        " data lines; meshtie reads one " +
                        "(no temperature dependence): " +
                        (k == "ELASTIC" ? "'E, nu'." : "'density'."));
      const auto  &f = c.data[0].first;
      const Where &w = c.data[0].second;
      if (k == "ELASTIC")
        {
          MESHTIE_REQUIRE(f.size() >= 2 && f.size() <= 3,
                          w.text() +
                            ": an *ELASTIC line is 'E, nu[, temperature]'.");
          current_material->E           = number(f[0], w, "Young's modulus");
          current_material->nu          = number(f[1], w, "Poisson's ratio");
          current_material->has_elastic = true;
        }
      else
        {
          MESHTIE_REQUIRE(f.size() >= 1 && f.size() <= 2,
                          w.text() +
                            ": a *DENSITY line is 'density[, temperature]'.");
          current_material->rho         = number(f[0], w, "density");
          current_material->has_density = true;
        }
    }

    /** *SOLID SECTION: an element set and its material. */
    void
    Deck::read_section(const Card &c)
    {
      c.allow({"ELSET", "MATERIAL"});
      sections.push_back(
        {upper(c.required("ELSET")), c.required("MATERIAL"), c.where});
      if (c.data.size() > 1 ||
          (c.data.size() == 1 && !c.data[0].first.empty() &&
           number(c.data[0].first[0], c.data[0].second, "thickness") != 1.))
        notes.push_back(
          "Note: the data line of *SOLID SECTION (" + c.where.text() +
          ") is a thickness for plane elements; a solid ignores it.");
    }

    /** *TIE: a slave and a master surface. */
    void
    Deck::read_tie(const Card &c)
    {
      c.allow({"NAME", "POSITION TOLERANCE", "ADJUST", "TYPE"});
      MESHTIE_REQUIRE(
        !c.has("TYPE") || upper(c.get("TYPE")) == "SURFACE TO SURFACE" ||
          upper(c.get("TYPE")) == "NODE TO SURFACE",
        c.where.text() + ": *TIE, TYPE=" + c.get("TYPE") +
          " is not a tie meshtie "
          "makes (it ties surfaces, node-to-face or by dual mortar).");
      MESHTIE_REQUIRE(
        c.data.size() == 1 && c.data[0].first.size() == 2,
        c.where.text() +
          ": *TIE needs one data line 'slave surface, master surface'.");
      ties.push_back({c.get("NAME"),
                      upper(c.data[0].first[0]),
                      upper(c.data[0].first[1]),
                      c.where});
      if (c.has("POSITION TOLERANCE") || c.has("ADJUST"))
        notes.push_back(
          "Note: *TIE " + c.get("NAME") + " (" + c.where.text() +
          "): POSITION TOLERANCE and ADJUST are not used; meshtie finds the "
          "tied nodes by its own criteria (gaps up to 'Gap tolerance' of the "
          "face size, subsection Contact) and keeps gaps without moving nodes.");
    }

    /** *BOUNDARY: prescribed degrees of freedom of nodes or node sets. */
    void
    Deck::read_boundary(const Card &c)
    {
      c.allow({"OP"});
      MESHTIE_REQUIRE(
        !c.has("OP") || upper(c.get("OP")) == "MOD",
        c.where.text() + ": *BOUNDARY, OP=" + c.get("OP") +
          ": meshtie keeps every support of the deck for the whole run (OP=MOD).");
      for (const auto &d : c.data)
        {
          const auto &f = d.first;
          MESHTIE_REQUIRE(
            f.size() >= 2 && f.size() <= 4,
            d.second.text() +
              ": a *BOUNDARY line is 'node or node set, first "
              "dof[, last dof[, value]]' or 'node set, ENCASTRE' (PINNED, XSYMM, "
              "YSYMM, ZSYMM).");
          Boundary b;
          b.target            = f[0];
          b.where             = d.second;
          b.value             = 0;
          const std::string t = upper(f[1]);
          if (!is_integer(t))
            {
              MESHTIE_REQUIRE(
                f.size() == 2,
                d.second.text() + ": '" + f[1] +
                  "' after a boundary type takes no more fields.");
              if (t == "ENCASTRE" || t == "PINNED")
                b.first = 1, b.last = 3;
              else if (t == "XSYMM")
                b.first = b.last = 1;
              else if (t == "YSYMM")
                b.first = b.last = 2;
              else if (t == "ZSYMM")
                b.first = b.last = 3;
              else
                throw InputError(
                  d.second.text() + ": boundary type '" + f[1] +
                  "': meshtie reads ENCASTRE, PINNED, XSYMM, YSYMM, ZSYMM or "
                  "degrees of freedom 1-3.");
            }
          else
            {
              b.first = static_cast<unsigned int>(
                id(f[1], d.second, "the first degree of freedom"));
              b.last = f.size() >= 3 && !f[2].empty() ?
                         static_cast<unsigned int>(
                           id(f[2], d.second, "the last degree of freedom")) :
                         b.first;
              MESHTIE_REQUIRE(
                b.first <= b.last && b.last <= 3,
                d.second.text() + ": degrees of freedom " + f[1] + " to " +
                  (f.size() >= 3 ? f[2] : f[1]) +
                  ": a solid has displacements 1, 2, 3 (no rotations).");
              if (f.size() == 4)
                b.value = number(f[3], d.second, "the prescribed displacement");
            }
          boundaries.push_back(b);
        }
    }

    /** *CLOAD: nodal forces of the open step. */
    void
    Deck::read_cload(const Card &c)
    {
      c.allow({"OP"});
      MESHTIE_REQUIRE(current_step != nullptr,
                      c.where.text() +
                        ": *CLOAD outside a *STEP; loads belong to a step.");
      Load l;
      l.where = c.where;
      for (const auto &d : c.data)
        {
          const auto &f = d.first;
          MESHTIE_REQUIRE(
            f.size() == 3,
            d.second.text() +
              ": a *CLOAD line is 'node or node set, dof, value'.");
          const long dof = id(f[1], d.second, "the degree of freedom");
          MESHTIE_REQUIRE(dof <= 3,
                          d.second.text() + ": degree of freedom " + f[1] +
                            ": a solid takes forces 1, 2, 3 (no moments).");
          const double v = number(f[2], d.second, "the force");
          for (const long n : node_set(f[0], d.second))
            {
              auto it = l.forces.emplace(n, Point3{{0, 0, 0}}).first;
              it->second[dof - 1] += v;
            }
        }
      if (current_step->kind == "FREQUENCY")
        notes.push_back("Note: *CLOAD in a *FREQUENCY step (" + c.where.text() +
                        ") is not used: natural modes take no loads.");
      else
        cloads.push_back(l);
    }

    /** *DLOAD: face pressures (P1..P6) and gravity (GRAV) of the open step. */
    void
    Deck::read_dload(const Card &c)
    {
      c.allow({"OP"});
      MESHTIE_REQUIRE(current_step != nullptr,
                      c.where.text() +
                        ": *DLOAD outside a *STEP; loads belong to a step.");
      std::map<double, Load> by_value;
      for (const auto &d : c.data)
        {
          const auto       &f = d.first;
          const std::string t = f.size() >= 2 ? upper(f[1]) : "";
          if (t == "GRAV")
            {
              MESHTIE_REQUIRE(
                f.size() == 6,
                d.second.text() +
                  ": a GRAV line is 'element set, GRAV, g, nx, ny, nz'.");
              const double g = number(f[2], d.second, "the acceleration");
              Point3       n{{number(f[3], d.second, "the direction"),
                              number(f[4], d.second, "the direction"),
                              number(f[5], d.second, "the direction")}};
              const double len = std::hypot(n[0], n[1], n[2]);
              MESHTIE_REQUIRE(len > 0,
                              d.second.text() +
                                ": the direction of GRAV is zero.");
              for (auto &x : n)
                x *= g / len;
              if (current_step->kind != "FREQUENCY")
                gravities.push_back({upper(f[0]), n, d.second});
              continue;
            }
          MESHTIE_REQUIRE(
            f.size() == 3 && t.size() == 2 && t[0] == 'P' && t[1] >= '1' &&
              t[1] <= '6',
            d.second.text() +
              ": a *DLOAD line is 'element or element set, P1..P6, "
              "pressure' or 'element set, GRAV, g, nx, ny, nz'; found '" +
              (f.size() > 1 ? f[1] : std::string()) +
              "' (meshtie reads no other "
              "distributed load).");
          const double v = number(f[2], d.second, "the pressure");
          Load        &l = by_value[v];
          l.pressure     = v;
          l.where        = d.second;
          for (const unsigned int e : element_set(f[0], d.second))
            l.faces.emplace_back(e, t[1] - '1');
        }
      if (current_step->kind == "FREQUENCY" && !by_value.empty())
        notes.push_back("Note: *DLOAD in a *FREQUENCY step (" + c.where.text() +
                        ") is not used: natural modes take no loads.");
      else
        for (auto &l : by_value)
          pressures.push_back(l.second);
    }

    /** *STEP: opens a step. */
    void
    Deck::read_step(const Card &c)
    {
      c.allow({"NLGEOM", "INC", "PERTURBATION", "NAME"});
      MESHTIE_REQUIRE(
        current_step == nullptr,
        c.where.text() +
          ": *STEP inside a step; close the previous one with *END STEP.");
      MESHTIE_REQUIRE(!c.has("NLGEOM") || upper(c.get("NLGEOM")) == "NO",
                      c.where.text() +
                        ": *STEP, NLGEOM: meshtie's analyses are linear "
                        "(small displacements); remove NLGEOM.");
      steps.push_back({"", 0, c.where});
      current_step = &steps.back();
    }

    /** *STATIC or *FREQUENCY: the procedure of the open step. */
    void
    Deck::read_procedure(const Card &c)
    {
      const std::string &k = c.keyword;
      MESHTIE_REQUIRE(current_step != nullptr && current_step->kind.empty(),
                      c.where.text() + ": *" + k +
                        " belongs to a *STEP, one procedure per step.");
      c.allow({"SOLVER", "STORAGE", "MATRIXSTORAGE", "DIRECT"});
      current_step->kind = k;
      if (k == "FREQUENCY")
        {
          MESHTIE_REQUIRE(
            c.data.size() == 1 && !c.data[0].first.empty(),
            c.where.text() +
              ": *FREQUENCY needs its data line 'number of modes'.");
          const auto &f = c.data[0].first;
          const long  m = id(f[0], c.data[0].second, "the number of modes");
          MESHTIE_REQUIRE(m <= 1000,
                          c.data[0].second.text() + ": " + f[0] +
                            " modes: meshtie computes at most 1000.");
          current_step->n_modes = static_cast<unsigned int>(m);
          MESHTIE_REQUIRE(
            f.size() < 2 || f[1].empty() ||
              number(f[1], c.data[0].second, "the lower frequency") == 0,
            c.data[0].second.text() + ": a lower frequency bound " + f[1] +
              ": meshtie computes the lowest modes; remove the bound.");
          if (f.size() >= 3 && !f[2].empty())
            notes.push_back("Note: the upper frequency bound of *FREQUENCY (" +
                            c.data[0].second.text() +
                            ") is not used; meshtie computes the " + f[0] +
                            " lowest modes.");
        }
    }

    /** *END STEP: closes the step, which must have a procedure. */
    void
    Deck::end_step(const Card &c)
    {
      MESHTIE_REQUIRE(current_step != nullptr,
                      c.where.text() + ": *END STEP without a *STEP.");
      MESHTIE_REQUIRE(!current_step->kind.empty(),
                      current_step->where.text() +
                        ": the *STEP has neither *STATIC nor *FREQUENCY; "
                        "meshtie runs those two procedures.");
      current_step = nullptr;
    }

    void
    Deck::read()
    {
      std::vector<std::string> stack;
      read_cards(file, cards, stack);
      MESHTIE_REQUIRE(!cards.empty(),
                      "deck '" + shown +
                        "': no keyword lines; a "
                        "CalculiX/Abaqus deck starts with *HEADING or *NODE.");
      const std::set<std::string> skipped = {"HEADING",
                                             "NODE FILE",
                                             "EL FILE",
                                             "NODE PRINT",
                                             "EL PRINT",
                                             "NODE OUTPUT",
                                             "ELEMENT OUTPUT",
                                             "OUTPUT",
                                             "CONTACT FILE",
                                             "CONTACT PRINT",
                                             "PREPRINT",
                                             "RESTART",
                                             "EXPANSION",
                                             "CONDUCTIVITY",
                                             "SPECIFIC HEAT",
                                             "SECTION PRINT",
                                             "ENERGY PRINT",
                                             "CONTACT OUTPUT"};
      std::set<std::string>       skipped_seen;
      current_material = nullptr;
      current_step     = nullptr;
      for (const Card &c : cards)
        {
          const std::string &k = c.keyword;
          if (k != "ELASTIC" && k != "DENSITY" && k != "EXPANSION" &&
              k != "CONDUCTIVITY" && k != "SPECIFIC HEAT")
            current_material = nullptr;
          if (skipped.count(k))
            {
              // the nodes a *NODE PRINT asks for become probes (their
              // displacement and stress in the log and summary.json)
              if (k == "NODE PRINT" && c.has("NSET"))
                for (const long n : node_set(c.get("NSET"), c.where))
                  if (std::find(print_nodes.begin(), print_nodes.end(), n) ==
                      print_nodes.end())
                    print_nodes.push_back(n);
              skipped_seen.insert("*" + k);
              continue;
            }
          if (k == "NODE")
            read_node(c);
          else if (k == "ELEMENT")
            read_element(c);
          else if (k == "NSET")
            read_set(c, true);
          else if (k == "ELSET")
            read_set(c, false);
          else if (k == "SURFACE")
            read_surface(c);
          else if (k == "MATERIAL")
            read_material(c);
          else if (k == "ELASTIC" || k == "DENSITY")
            read_property(c);
          else if (k == "SOLID SECTION")
            read_section(c);
          else if (k == "TIE")
            read_tie(c);
          else if (k == "BOUNDARY")
            read_boundary(c);
          else if (k == "CLOAD")
            read_cload(c);
          else if (k == "DLOAD")
            read_dload(c);
          else if (k == "STEP")
            read_step(c);
          else if (k == "STATIC" || k == "FREQUENCY")
            read_procedure(c);
          else if (k == "END STEP")
            end_step(c);
          else
            throw InputError(
              c.where.text() + ": the keyword *" + k +
              " is not read by meshtie. It reads *NODE, *ELEMENT, *NSET, *ELSET, "
              "*SURFACE, *MATERIAL, *ELASTIC, *DENSITY, *SOLID SECTION, *TIE, "
              "*BOUNDARY, *CLOAD, *DLOAD, *STEP, *STATIC, *FREQUENCY, *END STEP and "
              "*INCLUDE (output requests and *HEADING are skipped); remove the "
              "keyword or model the deck without it.");
        }
      MESHTIE_REQUIRE(current_step == nullptr,
                      current_step ?
                        current_step->where.text() +
                          ": the *STEP is not closed by *END STEP." :
                        "");
      if (!skipped_seen.empty())
        {
          std::string s;
          for (const auto &k : skipped_seen)
            s += (s.empty() ? "" : ", ") + k;
          notes.push_back(
            "Note: " + s +
            " skipped (meshtie writes its own results: the log, "
            "summary.json and the graphics of subsection Output).");
        }
      MESHTIE_REQUIRE(!elements.empty(),
                      "deck '" + shown + "': no elements (*ELEMENT).");
      MESHTIE_REQUIRE(!steps.empty(),
                      "deck '" + shown +
                        "': no *STEP; meshtie runs a step with *STATIC or "
                        "*FREQUENCY (e.g. '*STEP' / '*STATIC' / '*END STEP').");
    }

  } // namespace abaqus
} // namespace meshtie
