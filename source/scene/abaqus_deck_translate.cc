// A read deck turned into meshtie's terms: bodies (the connected parts of
// each section), their boundary faces, the named face groups that supports,
// loads and ties use, the tie pairs, the supports, the nodal forces (as
// uniform tractions of connected face sets, or point forces), pressures and
// gravity.
#include <algorithm>
#include <cmath>
#include <string>

#include "abaqus_deck_model.h"

namespace meshtie
{
  namespace abaqus
  {
    void
    Deck::make_bodies()
    {
      // every element in one section
      for (unsigned int s = 0; s < sections.size(); ++s)
        {
          const auto it = elsets.find(sections[s].elset);
          MESHTIE_REQUIRE(it != elsets.end(),
                          sections[s].where.text() + ": the element set " +
                            sections[s].elset +
                            " of *SOLID SECTION is not defined.");
          bool known = false;
          for (const auto &m : materials)
            if (upper(m.name) == upper(sections[s].material))
              known = true;
          MESHTIE_REQUIRE(
            known,
            sections[s].where.text() + ": the material " +
              sections[s].material +
              " of *SOLID SECTION is not defined by a *MATERIAL.");
          for (const unsigned int e :
               element_set(sections[s].elset, sections[s].where))
            {
              MESHTIE_REQUIRE(elements[e].section < 0 ||
                                elements[e].section == static_cast<int>(s),
                              sections[s].where.text() + ": element " +
                                std::to_string(elements[e].id) +
                                " is in two *SOLID SECTIONs (" +
                                sections[elements[e].section].elset + " and " +
                                sections[s].elset + ").");
              elements[e].section = s;
            }
        }
      for (const auto &e : elements)
        MESHTIE_REQUIRE(
          e.section >= 0,
          "deck '" + shown + "': element " + std::to_string(e.id) +
            " is in no *SOLID SECTION; give every element a section (its material).");
      // bodies: the connected parts of each section
      std::map<long, unsigned int> node_number;
      for (const long n : node_order)
        node_number.emplace(n, node_number.size());
      for (unsigned int s = 0; s < sections.size(); ++s)
        {
          Partition                 p(node_number.size());
          std::vector<unsigned int> members;
          for (unsigned int e = 0; e < elements.size(); ++e)
            if (elements[e].section == static_cast<int>(s))
              {
                members.push_back(e);
                for (const long n : elements[e].nodes)
                  p.join(node_number[n], node_number[elements[e].nodes[0]]);
              }
          std::map<unsigned int, int> part_body;
          for (const unsigned int e : members)
            {
              const unsigned int root =
                p.find(node_number[elements[e].nodes[0]]);
              auto it = part_body.find(root);
              if (it == part_body.end())
                {
                  it = part_body.emplace(root, body_names.size()).first;
                  body_names.push_back(set_spelling.count(sections[s].elset) ?
                                         set_spelling[sections[s].elset] :
                                         sections[s].elset);
                  body_section.push_back(s);
                }
              elements[e].body = it->second;
            }
          if (part_body.size() > 1)
            {
              unsigned int k = 0;
              for (unsigned int b = 0; b < body_names.size(); ++b)
                if (body_section[b] == static_cast<int>(s))
                  body_names[b] += "_" + std::to_string(++k);
              notes.push_back("Note: the elements of *SOLID SECTION, ELSET=" +
                              sections[s].elset + " form " +
                              std::to_string(part_body.size()) +
                              " separate parts: they are the bodies " +
                              body_names[body_names.size() - k] + " to " +
                              body_names.back() + ".");
            }
        }
      // bodies of the same name (two sections on sets of one name cannot be; a
      // body name that is a set name of another section's part can)
      std::set<std::string> seen;
      for (const auto &b : body_names)
        MESHTIE_REQUIRE(
          seen.insert(upper(b)).second,
          "deck '" + shown + "': two bodies would be named " + b +
            "; rename one of the element sets of the *SOLID SECTIONs.");
      // the boundary faces of each body
      std::map<FaceKey, std::vector<Face>> all;
      for (unsigned int e = 0; e < elements.size(); ++e)
        for (unsigned int f = 0; f < 6; ++f)
          all[face_key(elements[e], f)].push_back({e, f, elements[e].body});
      for (const auto &k : all)
        {
          std::map<int, unsigned int> per_body;
          for (const auto &f : k.second)
            ++per_body[f.body];
          for (const auto &f : k.second)
            {
              MESHTIE_REQUIRE(per_body[f.body] <= 2,
                              "deck '" + shown +
                                "': more than two elements of body " +
                                body_names[f.body] + " share a face (element " +
                                std::to_string(elements[f.element].id) +
                                "); check the mesh.");
              if (per_body[f.body] == 1)
                boundary_faces[k.first].push_back(f);
            }
        }
    }

    std::vector<FaceKey>
    Deck::covered_faces(const std::set<long> &set,
                        const std::string    &what,
                        const Where          &w,
                        const std::string    &hint,
                        std::vector<long>    *alone_nodes) const
    {
      std::vector<FaceKey> faces;
      std::set<long>       on_faces;
      for (const auto &k : boundary_faces)
        {
          const Face &f  = k.second[0];
          const auto  fn = face_nodes(elements[f.element], f.face);
          if (std::all_of(fn.begin(), fn.end(), [&](const long n) {
                return set.count(n) > 0;
              }))
            {
              faces.push_back(k.first);
              on_faces.insert(fn.begin(), fn.end());
            }
        }
      std::vector<long> alone;
      for (const long n : set)
        if (on_faces.count(n) == 0)
          alone.push_back(n);
      if (alone_nodes != nullptr)
        {
          *alone_nodes = alone;
          return faces;
        }
      if (!alone.empty())
        {
          const Point3 &x = nodes.at(alone[0]);
          throw InputError(
            w.text() + ": " + std::to_string(alone.size()) + " of the " +
            std::to_string(set.size()) + " nodes of " + what +
            " lie on no boundary face all of whose nodes are in it (node " +
            std::to_string(alone[0]) + " at (" + fmt3(x, ", ") +
            ")). meshtie prescribes displacements and applies nodal forces on "
            "faces: point supports, edges, and nodes inside a body are not read. "
            "Give the nodes of whole element faces (or a *SURFACE)." +
            hint);
        }
      return faces;
    }


    unsigned int
    Deck::add_group(const std::string          &use,
                    std::string                 name,
                    const std::vector<FaceKey> &faces,
                    const Where                &w)
    {
      const auto it = group_of_use.find(use);
      if (it != group_of_use.end())
        return it->second;
      for (auto &c : name)
        if (c == ',' || c == ';' || c == ':' || c == '"' || c == ' ')
          c = '_';
      const std::string base = name;
      for (unsigned int k = 2; !taken_names.insert(upper(name)).second; ++k)
        name = base + "_" + std::to_string(k);
      const unsigned int g = group.size();
      for (const auto &f : faces)
        {
          const auto other = face_group.find(f);
          MESHTIE_REQUIRE(
            other == face_group.end(),
            w.text() + ": a face of element " +
              std::to_string(elements[boundary_faces.at(f)[0].element].id) +
              " is in both " +
              group[other == face_group.end() ? 0 : other->second].name +
              " and " + name +
              "; meshtie gives a face one condition (a support, a "
              "load or a tie). Split the sets.");
          face_group[f] = g;
        }
      group.push_back({name, faces});
      group_of_use[use] = g;
      return g;
    }

    std::vector<FaceKey>
    Deck::element_faces(
      const std::vector<std::pair<unsigned int, unsigned int>> &ef,
      const std::string                                        &what,
      const Where                                              &w) const
    {
      std::vector<FaceKey> faces;
      for (const auto &p : ef)
        {
          const FaceKey k = face_key(elements[p.first], p.second);
          MESHTIE_REQUIRE(boundary_faces.count(k) > 0,
                          w.text() + ": face S" + std::to_string(p.second + 1) +
                            " of element " +
                            std::to_string(elements[p.first].id) + " (" + what +
                            ") is inside its body, not on its boundary.");
          faces.push_back(k);
        }
      std::sort(faces.begin(), faces.end());
      faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
      return faces;
    }

    std::set<int>
    Deck::bodies_of(const unsigned int g) const
    {
      std::set<int> b;
      for (const auto &f : group[g].faces)
        for (const auto &bf : boundary_faces.at(f))
          b.insert(bf.body);
      return b;
    }

    void
    Deck::add_pair(const int slave, const int master)
    {
      for (const auto &p : pairs)
        if ((p.first == slave && p.second == master) ||
            (p.first == master && p.second == slave))
          return;
      pairs.emplace_back(slave, master);
    }

    /** The group of the surface @p name of *TIE @p t. */
    unsigned int
    Deck::surface_group(const std::string &name, const Tie &t)
    {
      const auto it = surfaces.find(name);
      MESHTIE_REQUIRE(it != surfaces.end(),
                      t.where.text() + ": the surface " + name + " of *TIE " +
                        t.name + " is not defined by a *SURFACE.");
      const Surface    &s  = it->second;
      const std::string sp = set_spelling["SURFACE " + name];
      const auto        faces =
        s.nodal ? covered_faces(std::set<long>(s.nodes.begin(), s.nodes.end()),
                                "the node surface " + sp,
                                s.where) :
                         element_faces(s.faces, "surface " + sp, s.where);
      return add_group("SURFACE " + name, sp, faces, s.where);
    }

    /** The tie pairs and the contact surfaces of each tied body: the *TIE
     * cards, then sections that share nodes (tied on their common faces). */
    void
    Deck::collect_ties()
    {
      for (const auto &t : ties)
        {
          const unsigned int gs = surface_group(t.slave, t),
                             gm = surface_group(t.master, t);
          bool any              = false;
          for (const int a : bodies_of(gs))
            for (const int b : bodies_of(gm))
              if (a != b)
                {
                  add_pair(a, b);
                  contact_groups[a].insert(gs);
                  contact_groups[b].insert(gm);
                  any = true;
                }
          MESHTIE_REQUIRE(any,
                          t.where.text() + ": *TIE " + t.name +
                            " ties surfaces of one body (" +
                            body_names[*bodies_of(gs).begin()] +
                            "); meshtie ties different bodies.");
        }
      std::map<std::pair<int, int>, std::vector<FaceKey>> shared;
      for (const auto &k : boundary_faces)
        if (k.second.size() == 2)
          shared[{std::min(k.second[0].body, k.second[1].body),
                  std::max(k.second[0].body, k.second[1].body)}]
            .push_back(k.first);
      for (const auto &s : shared)
        {
          const unsigned int g =
            add_group("SHARED " + std::to_string(s.first.first) + " " +
                        std::to_string(s.first.second),
                      "SHARED_" + body_names[s.first.first] + "_" +
                        body_names[s.first.second],
                      s.second,
                      Where{file, 0});
          add_pair(s.first.first, s.first.second);
          contact_groups[s.first.first].insert(g);
          contact_groups[s.first.second].insert(g);
          notes.push_back(
            "Note: the bodies " + body_names[s.first.first] + " and " +
            body_names[s.first.second] + " share the nodes of " +
            std::to_string(s.second.size()) + " faces: they are tied there.");
        }
    }

    /** Per node set of *BOUNDARY, its face group and prescribed components. */
    void
    Deck::collect_supports()
    {
      std::map<std::string, unsigned int> support_of_target;
      for (const auto &b : boundaries)
        {
          const std::string key = upper(b.target);
          auto              it  = support_of_target.find(key);
          if (it == support_of_target.end())
            {
              const auto        set  = node_set(b.target, b.where);
              const std::string what = is_integer(b.target) ?
                                         "node " + b.target :
                                         "node set " + b.target;
              const auto        faces =
                covered_faces(std::set<long>(set.begin(), set.end()),
                              what,
                              b.where);
              Support s;
              s.name =
                is_integer(b.target) ?
                  "NODE_" + b.target :
                  (set_spelling.count(key) ? set_spelling[key] : b.target);
              s.group = add_group("NSET " + key, s.name, faces, b.where);
              it      = support_of_target.emplace(key, supports.size()).first;
              supports.push_back(s);
            }
          Support &s = supports[it->second];
          for (unsigned int d = b.first; d <= b.last; ++d)
            {
              MESHTIE_REQUIRE(!s.fixed[d - 1] || s.value[d - 1] == b.value,
                              b.where.text() + ": degree of freedom " +
                                std::to_string(d) + " of " + b.target +
                                " is prescribed twice with different values.");
              s.fixed[d - 1] = true;
              s.value[d - 1] = b.value;
            }
        }
    }

    /** Per *CLOAD, the connected sets of faces its nodes cover, each with the
     * total force (applied as a uniform traction); nodes on no such face
     * become point forces. */
    void
    Deck::collect_forces()
    {
      unsigned int point_force_cards = 0;
      std::string  first_point_force;
      for (unsigned int c = 0; c < cloads.size(); ++c)
        {
          const Load    &l = cloads[c];
          std::set<long> set;
          for (const auto &f : l.forces)
            set.insert(f.first);
          std::vector<long> alone;
          const auto        faces =
            covered_faces(set, "the *CLOAD", l.where, "", &alone);
          for (const long n : alone)
            point_forces.emplace_back(nodes.at(n), l.forces.at(n));
          if (!alone.empty() && point_force_cards == 0)
            first_point_force = l.where.text() + " (node " +
                                std::to_string(alone[0]) + " at (" +
                                fmt3(nodes.at(alone[0]), ", ") + "))";
          point_force_cards += alone.empty() ? 0 : 1;
          // connected sets of faces of one body
          Partition                                    p(faces.size());
          std::map<std::pair<int, long>, unsigned int> first_with;
          for (unsigned int i = 0; i < faces.size(); ++i)
            {
              const Face &f = boundary_faces.at(faces[i])[0];
              for (const long n : face_nodes(elements[f.element], f.face))
                {
                  const auto it =
                    first_with.emplace(std::make_pair(f.body, n), i).first;
                  p.join(i, it->second);
                }
            }
          std::map<unsigned int, std::vector<FaceKey>> parts;
          for (unsigned int i = 0; i < faces.size(); ++i)
            parts[p.find(i)].push_back(faces[i]);
          std::set<long> assigned;
          for (const auto &part : parts)
            add_force(l, c, part.first, part.second, assigned);
        }
      if (!point_forces.empty())
        notes.push_back(
          "Warning: " + std::to_string(point_forces.size()) + " nodes of " +
          std::to_string(point_force_cards) +
          " *CLOAD card(s) lie on no element face all of whose nodes their "
          "card loads (the first: " +
          first_point_force +
          "): their forces act as point forces ('Point forces' of subsection "
          "Loads). The displacement under a point force grows without bound "
          "as the mesh is refined: read the answer away from it, or load "
          "whole faces (their nodes' forces become a uniform traction) or use "
          "*DLOAD pressure.");
    }

    /** The Force of the faces @p part (number @p part_id) of *CLOAD @p c: the
     * total of the nodal forces of its nodes not in @p assigned (which it
     * extends), with a warning where their moment about the faces' centroid
     * is more than a uniform traction can have. */
    void
    Deck::add_force(const Load                 &l,
                    const unsigned int          c,
                    const unsigned int          part_id,
                    const std::vector<FaceKey> &part,
                    std::set<long>             &assigned)
    {
      const Face &f0 = boundary_faces.at(part[0])[0];
      Force       force;
      force.body = f0.body;
      // the nodes of this part not yet given to another part, and the
      // area and centroid of the part (corners: bilinear faces)
      std::set<long> mine;
      double         area = 0;
      Point3         centroid{{0, 0, 0}};
      for (const auto &k : part)
        {
          const Face &f = boundary_faces.at(k)[0];
          for (const long n : face_nodes(elements[f.element], f.face))
            if (assigned.insert(n).second)
              mine.insert(n);
          std::array<Point3, 4> x;
          for (unsigned int i = 0; i < 4; ++i)
            x[i] = nodes.at(elements[f.element].nodes[abaqus_faces[f.face][i]]);
          Point3 d1, d2;
          for (unsigned int d = 0; d < 3; ++d)
            d1[d] = x[2][d] - x[0][d], d2[d] = x[3][d] - x[1][d];
          const double a = 0.5 * std::hypot(d1[1] * d2[2] - d1[2] * d2[1],
                                            d1[2] * d2[0] - d1[0] * d2[2],
                                            d1[0] * d2[1] - d1[1] * d2[0]);
          area += a;
          for (unsigned int d = 0; d < 3; ++d)
            centroid[d] += a * 0.25 * (x[0][d] + x[1][d] + x[2][d] + x[3][d]);
        }
      double size = 0, magnitude = 0;
      for (unsigned int d = 0; d < 3; ++d)
        centroid[d] /= area;
      Point3 moment{{0, 0, 0}};
      for (const long n : mine)
        {
          const Point3 &fn = l.forces.at(n), &x = nodes.at(n);
          Point3        r;
          for (unsigned int d = 0; d < 3; ++d)
            {
              force.total[d] += fn[d];
              r[d] = x[d] - centroid[d];
            }
          size = std::max(size, std::hypot(r[0], r[1], r[2]));
          magnitude += std::hypot(fn[0], fn[1], fn[2]);
          moment[0] += r[1] * fn[2] - r[2] * fn[1];
          moment[1] += r[2] * fn[0] - r[0] * fn[2];
          moment[2] += r[0] * fn[1] - r[1] * fn[0];
        }
      const double total =
        std::hypot(force.total[0], force.total[1], force.total[2]);
      const std::string name = "CLOAD_" + std::to_string(forces.size() + 1);
      MESHTIE_REQUIRE(
        total > 1e-6 * magnitude,
        l.where.text() + ": the nodal forces of this *CLOAD on " +
          std::to_string(part.size()) + " faces of body " +
          body_names[force.body] +
          " sum to zero (a couple or a self-balanced "
          "load); meshtie applies nodal forces as the uniform traction of their "
          "total and cannot apply this one. Use *DLOAD pressure.");
      const double m = std::hypot(moment[0], moment[1], moment[2]) /
                       (total * std::max(size, 1e-300));
      if (m > 1e-2)
        notes.push_back(
          "Warning: the nodal forces of the *CLOAD at " + l.where.text() +
          " on " + std::to_string(part.size()) + " faces of body " +
          body_names[force.body] + " (" + name +
          ") are applied as the uniform "
          "traction of their total (" +
          fmt3(force.total, ", ") +
          "); their moment about the faces' centroid is " + std::to_string(m) +
          " x total x size, which a uniform traction does "
          "not have: near the load the answer differs, far from it not (Saint-"
          "Venant). Use *DLOAD pressure or a traction for a distributed load.");
      force.group =
        add_group("CLOAD " + std::to_string(c) + " " + std::to_string(part_id),
                  name,
                  part,
                  l.where);
      forces.push_back(force);
    }

    /** One face group per *DLOAD pressure value; the boundary-id budget. */
    void
    Deck::collect_pressures()
    {
      for (unsigned int i = 0; i < pressures.size(); ++i)
        {
          const auto faces =
            element_faces(pressures[i].faces, "*DLOAD", pressures[i].where);
          pressure_groups.emplace_back(add_group("DLOAD " + std::to_string(i),
                                                 "DLOAD_" +
                                                   std::to_string(i + 1),
                                                 faces,
                                                 pressures[i].where),
                                       pressures[i].pressure);
        }
      MESHTIE_REQUIRE(
        group.size() <= 254,
        "deck '" + shown + "': needs " + std::to_string(group.size()) +
          " face sets (supports, loads, ties); meshtie's boundary ids hold 254. "
          "Merge sets of the same condition.");
    }

    /** GRAV on the whole model (subsection Loads) or on whole bodies (their
     * body force). */
    void
    Deck::collect_gravity()
    {
      const unsigned int n_bodies = body_names.size();
      for (const auto &g : gravities)
        {
          std::set<int>          bodies;
          std::set<unsigned int> members;
          for (const unsigned int e : element_set(g.elset, g.where))
            {
              bodies.insert(elements[e].body);
              members.insert(e);
            }
          for (unsigned int e = 0; e < elements.size(); ++e)
            MESHTIE_REQUIRE(
              members.count(e) > 0 || bodies.count(elements[e].body) == 0,
              g.where.text() + ": GRAV on " + g.elset + " takes part of body " +
                body_names[elements[e].body] + " (element " +
                std::to_string(elements[e].id) +
                " is not in it); meshtie gives a body one body force: give GRAV to "
                "whole sections.");
          if (bodies.size() == n_bodies)
            for (unsigned int d = 0; d < 3; ++d)
              gravity[d] += g.g[d];
          else
            for (const int b : bodies)
              for (unsigned int d = 0; d < 3; ++d)
                body_gravity[b][d] += g.g[d];
        }
    }
  } // namespace abaqus
} // namespace meshtie
