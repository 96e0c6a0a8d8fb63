// The mesh cards of a CalculiX/Abaqus deck: *NODE, *ELEMENT (with the
// mid-face nodes of C3D27 found by position), *NSET, *ELSET and *SURFACE, and
// the node and element sets that the other cards name.
#include <algorithm>
#include <cmath>
#include <string>

#include "abaqus_deck_model.h"

namespace meshtie
{
  namespace abaqus
  {
    std::vector<long>
    Deck::node_set(const std::string &target, const Where &w) const
    {
      if (is_integer(target))
        {
          const long n = id(target, w, "a node");
          MESHTIE_REQUIRE(nodes.count(n) > 0,
                          w.text() + ": node " + target +
                            " is not defined by a *NODE.");
          return {n};
        }
      const auto it = nsets.find(upper(target));
      MESHTIE_REQUIRE(it != nsets.end(),
                      w.text() + ": '" + target +
                        "' is neither a node number nor a node set "
                        "defined before it (*NSET, NSET=" +
                        target + " or *NODE, NSET=" + target + ").");
      return it->second;
    }

    std::vector<unsigned int>
    Deck::element_set(const std::string &target, const Where &w) const
    {
      std::vector<long> ids;
      if (is_integer(target))
        ids.push_back(id(target, w, "an element"));
      else
        {
          const auto it = elsets.find(upper(target));
          MESHTIE_REQUIRE(it != elsets.end(),
                          w.text() + ": '" + target +
                            "' is neither an element number nor an element "
                            "set defined before it (*ELSET, ELSET=" +
                            target + " or *ELEMENT, ELSET=" + target + ").");
          ids = it->second;
        }
      std::vector<unsigned int> out;
      for (const long i : ids)
        {
          const auto e = element_index.find(i);
          MESHTIE_REQUIRE(e != element_index.end(),
                          w.text() + ": element " + std::to_string(i) +
                            " (of '" + target +
                            "') is not defined by an *ELEMENT.");
          out.push_back(e->second);
        }
      return out;
    }

    void
    Deck::read_node(const Card &c)
    {
      c.allow({"NSET", "SYSTEM"});
      MESHTIE_REQUIRE(
        !c.has("SYSTEM") || upper(c.get("SYSTEM")) == "R",
        c.where.text() + ": *NODE, SYSTEM=" + c.get("SYSTEM") +
          ": meshtie reads rectangular coordinates only (SYSTEM=R).");
      std::vector<long> *set = nullptr;
      if (c.has("NSET"))
        {
          set_spelling[upper(c.required("NSET"))] = c.get("NSET");
          set = &nsets[upper(c.get("NSET"))];
        }
      for (const auto &d : c.data)
        {
          const auto &f = d.first;
          MESHTIE_REQUIRE(f.size() >= 2 && f.size() <= 4,
                          d.second.text() +
                            ": a *NODE line is 'number, x, y, z'; found " +
                            std::to_string(f.size()) + " fields.");
          const long n = id(f[0], d.second, "a node number");
          Point3     x{{0, 0, 0}};
          for (unsigned int k = 1; k < f.size(); ++k)
            x[k - 1] = f[k].empty() ?
                         0. :
                         number(f[k], d.second, "a coordinate of node " + f[0]);
          MESHTIE_REQUIRE(nodes.emplace(n, x).second,
                          d.second.text() + ": node " + f[0] +
                            " is defined twice; give every node "
                            "its own number.");
          node_order.push_back(n);
          if (set)
            set->push_back(n);
        }
    }

    void
    Deck::read_element(const Card &c)
    {
      c.allow({"TYPE", "ELSET"});
      const std::string type = upper(c.required("TYPE"));
      unsigned int      n    = 0;
      for (const auto &t : std::vector<std::pair<std::string, unsigned int>>{
             {"C3D8", 8}, {"C3D20", 20}, {"C3D27", 27}})
        if (type.rfind(t.first, 0) == 0)
          {
            const std::string tail = type.substr(t.first.size());
            if (tail == "" || tail == "R" || tail == "H" || tail == "I" ||
                tail == "RH" || tail == "IH")
              n = t.second;
          }
      MESHTIE_REQUIRE(
        n > 0,
        c.where.text() + ": element type " + type +
          ": meshtie reads hexahedra (C3D8, C3D20, C3D20R, C3D27 and their H, I, R "
          "variants). Tetrahedra, wedges, shells and beams are not read; gmsh turns a "
          "volume into hexahedra (Mesh.SubdivisionAlgorithm = 2), see the README.");
      if (type != "C3D8" && type != "C3D20" && type != "C3D27" &&
          noted_types.insert(type).second)
        notes.push_back(
          "Note: element type " + type + " (" + c.where.text() +
          ") is read as a full-integration spectral element of its order; the "
          "reduced integration, hybrid or incompatible-mode formulation of the deck "
          "is not reproduced.");
      std::vector<long> *set = nullptr;
      if (c.has("ELSET"))
        {
          set_spelling[upper(c.required("ELSET"))] = c.get("ELSET");
          set = &elsets[upper(c.get("ELSET"))];
        }
      std::vector<std::string> pending;
      Where                    start;
      const auto               finish = [&]() {
        Element e;
        e.id      = id(pending[0], start, "an element number");
        e.n_nodes = n;
        e.type    = type;
        for (unsigned int k = 1; k <= n; ++k)
          {
            const long v =
              id(pending[k],
                 start,
                 "node " + std::to_string(k) + " of element " + pending[0]);
            MESHTIE_REQUIRE(nodes.count(v) > 0,
                            start.text() + ": element " + pending[0] +
                              " names node " + pending[k] +
                              ", which no *NODE before it defines.");
            e.nodes.push_back(v);
          }
        std::set<long> distinct(e.nodes.begin(), e.nodes.end());
        MESHTIE_REQUIRE(distinct.size() == n,
                        start.text() + ": element " + pending[0] +
                          " names a node twice; a " + type + " has " +
                          std::to_string(n) +
                          " distinct nodes (a collapsed hexahedron is "
                                        "not read).");
        MESHTIE_REQUIRE(element_index.emplace(e.id, elements.size()).second,
                        start.text() + ": element " + pending[0] +
                          " is defined twice.");
        if (n == 27)
          assign_face_centres(e, start);
        elements.push_back(e);
        if (set)
          set->push_back(e.id);
        pending.clear();
      };
      for (const auto &d : c.data)
        {
          if (pending.empty())
            start = d.second;
          for (const auto &f : d.first)
            pending.push_back(f);
          MESHTIE_REQUIRE(pending.size() <= n + 1,
                          start.text() + ": element " + pending[0] +
                            " has more than the " + std::to_string(n) +
                            " nodes of a " + type + ".");
          if (pending.size() == n + 1)
            finish();
          // a record continues on the next line after a comma or a full line of
          // 16
          else if (!d.second.comma_end && d.first.size() < 16)
            throw InputError(start.text() + ": element " + pending[0] +
                             " has " + std::to_string(pending.size() - 1) +
                             " nodes; a " + type + " has " + std::to_string(n) +
                             " (a line that continues ends with a comma).");
        }
      MESHTIE_REQUIRE(
        pending.empty(),
        start.text() + ": element " + (pending.empty() ? "" : pending[0]) +
          " has " + std::to_string(pending.empty() ? 0 : pending.size() - 1) +
          " nodes; a " + type + " has " + std::to_string(n) + ".");
    }

    void
    Deck::assign_face_centres(Element &e, const Where &w) const
    {
      // nodes 21-26: the mid-face nodes, each matched to the face whose
      // eight other nodes it is closest to the mean of
      std::array<bool, 6> taken{{false, false, false, false, false, false}};
      double              size = 0;
      for (unsigned int i = 0; i < 8; ++i)
        for (unsigned int d = 0; d < 3; ++d)
          size = std::max(size,
                          std::abs(nodes.at(e.nodes[i])[d] -
                                   nodes.at(e.nodes[0])[d]));
      for (unsigned int k = 20; k < 26; ++k)
        {
          const Point3 &x    = nodes.at(e.nodes[k]);
          int           best = -1;
          double        dist = 0;
          for (unsigned int f = 0; f < 6; ++f)
            {
              Element probe = e;
              probe.n_nodes = 20;
              const auto fn = face_nodes(probe, f);
              Point3     mean{{0, 0, 0}};
              for (const long v : fn)
                for (unsigned int d = 0; d < 3; ++d)
                  mean[d] += nodes.at(v)[d] / fn.size();
              const double r =
                std::hypot(x[0] - mean[0], x[1] - mean[1], x[2] - mean[2]);
              if (best < 0 || r < dist)
                {
                  best = f;
                  dist = r;
                }
            }
          MESHTIE_REQUIRE(!taken[best] && dist < 0.25 * size,
                          w.text() +
                            ": the mid-face nodes 21-26 of C3D27 element " +
                            std::to_string(e.id) +
                            " do not sit one on each face of the element; "
                            "check its node list.");
          taken[best]         = true;
          e.face_centre[best] = e.nodes[k];
        }
    }

    void
    Deck::read_set(const Card &c, const bool nodal)
    {
      const std::string key = nodal ? "NSET" : "ELSET";
      c.allow({key, "GENERATE", "INTERNAL", "UNSORTED"});
      const std::string name = upper(c.required(key));
      set_spelling[name]     = c.get(key);
      std::vector<long> &set = (nodal ? nsets : elsets)[name];
      for (const auto &d : c.data)
        {
          if (c.has("GENERATE"))
            {
              const auto &f = d.first;
              MESHTIE_REQUIRE(f.size() == 2 || f.size() == 3,
                              d.second.text() + ": a *" + key +
                                ", GENERATE line is 'first, last[, step]'.");
              const long a = id(f[0], d.second, "the first number"),
                         b = id(f[1], d.second, "the last number");
              const long s = f.size() == 3 ? id(f[2], d.second, "the step") : 1;
              MESHTIE_REQUIRE(b >= a && (b - a) / s < 100000000,
                              d.second.text() + ": GENERATE from " + f[0] +
                                " to " + f[1] + " is empty or too long.");
              for (long i = a; i <= b; i += s)
                set.push_back(i);
              continue;
            }
          for (const auto &f : d.first)
            {
              if (f.empty())
                continue;
              if (is_integer(f))
                {
                  set.push_back(id(f, d.second, "a member of the set"));
                  continue;
                }
              const auto &sets = nodal ? nsets : elsets;
              const auto  it   = sets.find(upper(f));
              MESHTIE_REQUIRE(
                it != sets.end() && upper(f) != name,
                d.second.text() + ": '" + f + "' in *" + key + ", " + key +
                  "=" + c.get(key) +
                  " is neither a number nor a set defined before it.");
              set.insert(set.end(), it->second.begin(), it->second.end());
            }
        }
      if (nodal)
        for (const long n : set)
          MESHTIE_REQUIRE(nodes.count(n) > 0,
                          c.where.text() + ": node " + std::to_string(n) +
                            " of node set " + c.get(key) +
                            " is not defined by a *NODE before it.");
    }

    void
    Deck::read_surface(const Card &c)
    {
      c.allow({"NAME", "TYPE"});
      const std::string name = upper(c.required("NAME"));
      const std::string type = c.has("TYPE") ? upper(c.get("TYPE")) : "ELEMENT";
      MESHTIE_REQUIRE(
        type == "ELEMENT" || type == "NODE",
        c.where.text() + ": *SURFACE, TYPE=" + c.get("TYPE") +
          ": meshtie reads TYPE=ELEMENT (element faces) and TYPE=NODE surfaces.");
      MESHTIE_REQUIRE(surfaces.count(name) == 0,
                      c.where.text() + ": the surface " + c.get("NAME") +
                        " is defined twice.");
      Surface &s                      = surfaces[name];
      set_spelling["SURFACE " + name] = c.get("NAME");
      s.nodal                         = type == "NODE";
      s.where                         = c.where;
      for (const auto &d : c.data)
        {
          const auto &f = d.first;
          MESHTIE_REQUIRE(!f.empty(),
                          d.second.text() + ": an empty *SURFACE line.");
          if (s.nodal)
            {
              MESHTIE_REQUIRE(
                f.size() <= 2,
                d.second.text() +
                  ": a *SURFACE, TYPE=NODE line is 'node or node set[, weight]'.");
              const auto n = node_set(f[0], d.second);
              s.nodes.insert(s.nodes.end(), n.begin(), n.end());
              continue;
            }
          const std::string face = f.size() == 2 ? upper(f[1]) : "";
          MESHTIE_REQUIRE(
            f.size() == 2 && face.size() == 2 && face[0] == 'S' &&
              face[1] >= '1' && face[1] <= '6',
            d.second.text() +
              ": a *SURFACE, TYPE=ELEMENT line is 'element or element "
              "set, S1..S6' (the face of a hexahedron); found '" +
              (f.size() > 1 ? f[1] : std::string("")) + "'.");
          for (const unsigned int e : element_set(f[0], d.second))
            s.faces.emplace_back(e, face[1] - '1');
        }
      MESHTIE_REQUIRE(!s.faces.empty() || !s.nodes.empty(),
                      c.where.text() + ": the surface " + c.get("NAME") +
                        " has no faces or nodes.");
    }

  } // namespace abaqus
} // namespace meshtie
