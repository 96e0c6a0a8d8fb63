#include <meshtie/base/exceptions.h>
#include <meshtie/scene/abaqus_deck.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <numeric>
#include <set>
#include <sstream>

namespace meshtie
{
  namespace
  {
    // ------------------------------------------------------------ cards

    struct Where
    {
      std::string  file;
      unsigned int line = 0;
      /** The data line ended in a comma (an element continues on the next
       * line). */
      bool comma_end = false;
      std::string
      text() const
      {
        // the file's name without its folders: the messages read the same on
        // every machine (an *INCLUDE names its file)
        return "deck '" + std::filesystem::path(file).filename().string() +
               "', line " + std::to_string(line);
      }
    };

    /** A keyword line with its parameters and the data lines under it. */
    struct Card
    {
      std::string keyword; // upper case, single spaces
      std::vector<std::pair<std::string, std::string>>
            params; // KEY (upper case), value as written
      Where where;
      std::vector<std::pair<std::vector<std::string>, Where>> data;

      bool
      has(const std::string &key) const
      {
        for (const auto &p : params)
          if (p.first == key)
            return true;
        return false;
      }
      std::string
      get(const std::string &key) const
      {
        for (const auto &p : params)
          if (p.first == key)
            return p.second;
        return "";
      }
      /** The value of @p key, which must be there and not be empty. */
      std::string
      required(const std::string &key) const
      {
        const std::string v = get(key);
        MESHTIE_REQUIRE(!v.empty(),
                        where.text() + ": *" + keyword +
                          " needs the parameter " + key + "= (e.g. '*" +
                          keyword + ", " + key + "=NAME').");
        return v;
      }
      /** Refuse every parameter not in @p allowed. */
      void
      allow(const std::set<std::string> &allowed) const
      {
        for (const auto &p : params)
          if (allowed.count(p.first) == 0)
            {
              std::string have;
              for (const auto &a : allowed)
                have += (have.empty() ? "" : ", ") + a;
              throw InputError(where.text() + ": *" + keyword +
                               " has the parameter '" + p.first +
                               (p.second.empty() ? "" : "=" + p.second) +
                               "', which meshtie does not read (it reads " +
                               (have.empty() ? std::string("none") : have) +
                               "); remove it or model the deck without it.");
            }
      }
    };

    std::string
    upper(std::string s)
    {
      for (auto &c : s)
        c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      return s;
    }

    std::string
    trim(const std::string &s)
    {
      const auto b = s.find_first_not_of(" \t\r\n");
      if (b == std::string::npos)
        return "";
      const auto e = s.find_last_not_of(" \t\r\n");
      return s.substr(b, e - b + 1);
    }

    /** Upper case, inner white space collapsed to one blank ('SOLID  SECTION').
     */
    std::string
    normalized(const std::string &s)
    {
      std::string out;
      bool        blank = false;
      for (const char c : trim(s))
        if (c == ' ' || c == '\t')
          blank = true;
        else
          {
            if (blank && !out.empty())
              out += ' ';
            blank = false;
            out +=
              static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
          }
      return out;
    }

    std::vector<std::string>
    split_commas(const std::string &line)
    {
      std::vector<std::string> fields;
      std::string              f;
      std::istringstream       in(line);
      while (std::getline(in, f, ','))
        fields.push_back(trim(f));
      if (!line.empty() && line.back() == ',')
        fields.push_back("");
      while (!fields.empty() && fields.back().empty())
        fields.pop_back();
      return fields;
    }

    void
    read_cards(const std::string        &file,
               std::vector<Card>        &cards,
               std::vector<std::string> &stack)
    {
      MESHTIE_REQUIRE(
        stack.size() < 20,
        "the *INCLUDE files of the deck nest more than 20 deep (from '" +
          stack.front() + "'); is a file including itself?");
      for (const auto &s : stack)
        MESHTIE_REQUIRE(std::filesystem::weakly_canonical(s) !=
                          std::filesystem::weakly_canonical(file),
                        "the deck file '" + file +
                          "' includes itself (through *INCLUDE); "
                          "remove the cycle.");
      std::ifstream in(file, std::ios::binary);
      MESHTIE_REQUIRE(
        in.good(),
        stack.empty() ?
          "cannot open the deck '" + file +
            "'. Check its path and permissions." :
          "cannot open the file '" + file + "' of an *INCLUDE in '" +
            stack.back() +
            "'. Check INPUT= (a relative path starts at the including file's folder).");
      stack.push_back(file);
      std::vector<std::string> lines;
      for (std::string l; std::getline(in, l);)
        {
          if (!l.empty() && l.back() == '\r')
            l.pop_back();
          lines.push_back(l);
        }
      for (unsigned int i = 0; i < lines.size(); ++i)
        {
          const std::string raw = lines[i];
          const Where       where{file, i + 1};
          MESHTIE_REQUIRE(
            raw.find('\0') == std::string::npos &&
              std::all_of(raw.begin(),
                          raw.end(),
                          [](const char c) {
                            return c == '\t' ||
                                   static_cast<unsigned char>(c) >= 32;
                          }),
            where.text() +
              ": the line holds control characters or binary data; "
              "a deck is a text file.");
          std::string line = trim(raw);
          if (line.empty() || line.rfind("**", 0) == 0)
            continue;
          if (line[0] == '*')
            {
              // a keyword line ending in a comma continues on the next line
              while (!line.empty() && line.back() == ',' &&
                     i + 1 < lines.size() && !trim(lines[i + 1]).empty() &&
                     trim(lines[i + 1])[0] != '*')
                line += trim(lines[++i]);
              std::vector<std::string> f = split_commas(line.substr(1));
              MESHTIE_REQUIRE(!f.empty() && !f[0].empty(),
                              where.text() + ": '" + raw +
                                "' is a '*' without a keyword.");
              Card c;
              c.keyword = normalized(f[0]);
              c.where   = where;
              for (unsigned int k = 1; k < f.size(); ++k)
                {
                  if (f[k].empty())
                    continue;
                  const auto eq = f[k].find('=');
                  if (eq == std::string::npos)
                    c.params.emplace_back(normalized(f[k]), "");
                  else
                    c.params.emplace_back(normalized(f[k].substr(0, eq)),
                                          trim(f[k].substr(eq + 1)));
                }
              if (c.keyword == "INCLUDE")
                {
                  c.allow({"INPUT"});
                  std::string name = c.required("INPUT");
                  if (name.size() >= 2 &&
                      (name.front() == '"' || name.front() == '\'') &&
                      name.back() == name.front())
                    name = name.substr(1, name.size() - 2);
                  std::filesystem::path p(name);
                  if (p.is_relative())
                    p = std::filesystem::path(file).parent_path() / p;
                  read_cards(p.string(), cards, stack);
                  continue;
                }
              cards.push_back(c);
            }
          else
            {
              MESHTIE_REQUIRE(
                !cards.empty(),
                where.text() + ": the data line '" + raw +
                  "' comes before the first keyword; a deck starts with a "
                  "keyword line (*HEADING, *NODE, ...).");
              Where w     = where;
              w.comma_end = line.back() == ',';
              cards.back().data.emplace_back(split_commas(line), w);
            }
        }
      stack.pop_back();
    }

    double
    number(const std::string &s, const Where &w, const std::string &what)
    {
      std::string t = s;
      for (auto &c : t)
        if (c == 'd' || c == 'D')
          c = 'e'; // Fortran exponents: 1.5D3
      errno             = 0;
      char        *end  = nullptr;
      const double v    = std::strtod(t.c_str(), &end);
      const bool   good = !t.empty() && end == t.c_str() + t.size() &&
                        errno == 0 && std::isfinite(v);
      MESHTIE_REQUIRE(good,
                      w.text() + ": '" + s + "' is not a finite number (" +
                        what + ").");
      return v;
    }

    bool
    is_integer(const std::string &s)
    {
      return !s.empty() && std::all_of(s.begin(), s.end(), [](const char c) {
        return std::isdigit(static_cast<unsigned char>(c)) != 0;
      });
    }

    long
    id(const std::string &s, const Where &w, const std::string &what)
    {
      MESHTIE_REQUIRE(is_integer(s) && s.size() <= 12 && std::stol(s) > 0,
                      w.text() + ": '" + s + "' is not a positive integer (" +
                        what + ").");
      return std::stol(s);
    }

    // ------------------------------------------------------------ elements

    // Abaqus/CalculiX hexahedra (0-based): corners 0-7 as gmsh; mid-edge
    // nodes 8-19 on these edges; faces S1..S6 by their corners.
    const int abaqus_edges[12][2] = {{0, 1},
                                     {1, 2},
                                     {2, 3},
                                     {3, 0},
                                     {4, 5},
                                     {5, 6},
                                     {6, 7},
                                     {7, 4},
                                     {0, 4},
                                     {1, 5},
                                     {2, 6},
                                     {3, 7}};
    const int abaqus_faces[6][4]  = {{0, 1, 2, 3},
                                     {4, 7, 6, 5},
                                     {0, 4, 5, 1},
                                     {1, 5, 6, 2},
                                     {2, 6, 7, 3},
                                     {3, 7, 4, 0}};
    // gmsh's edges and faces of hex20/hex27 (as in gmsh_high_order.cc)
    const int gmsh_edges[12][2] = {{0, 1},
                                   {0, 3},
                                   {0, 4},
                                   {1, 2},
                                   {1, 5},
                                   {2, 3},
                                   {2, 6},
                                   {3, 7},
                                   {4, 5},
                                   {4, 7},
                                   {5, 6},
                                   {6, 7}};
    const int gmsh_faces[6][4]  = {{0, 1, 2, 3},
                                   {0, 1, 4, 5},
                                   {0, 3, 4, 7},
                                   {1, 2, 5, 6},
                                   {2, 3, 6, 7},
                                   {4, 5, 6, 7}};

    using Point3  = std::array<double, 3>;
    using FaceKey = std::array<long, 4>;

    struct Element
    {
      long              id;
      unsigned int      n_nodes; // 8, 20 or 27
      std::string       type;
      std::vector<long> nodes; // Abaqus order
      int               section = -1;
      int               body    = -1;
      /** For C3D27: the mid-face node of face S1..S6 (found by position). */
      std::array<long, 6> face_centre{{0, 0, 0, 0, 0, 0}};
    };

    /** The nodes of face @p f (0-based) of @p e: corners, mid-edge nodes,
     * centre. */
    std::vector<long>
    face_nodes(const Element &e, const unsigned int f)
    {
      std::vector<long> n;
      for (const int c : abaqus_faces[f])
        n.push_back(e.nodes[c]);
      if (e.n_nodes >= 20)
        for (unsigned int k = 0; k < 12; ++k)
          {
            const int *c  = abaqus_faces[f];
            const auto in = [&](const int v) {
              return std::find(c, c + 4, v) != c + 4;
            };
            if (in(abaqus_edges[k][0]) && in(abaqus_edges[k][1]))
              n.push_back(e.nodes[8 + k]);
          }
      if (e.n_nodes == 27)
        n.push_back(e.face_centre[f]);
      return n;
    }

    FaceKey
    face_key(const Element &e, const unsigned int f)
    {
      FaceKey k;
      for (unsigned int i = 0; i < 4; ++i)
        k[i] = e.nodes[abaqus_faces[f][i]];
      std::sort(k.begin(), k.end());
      return k;
    }

    /** A boundary face of a body. */
    struct Face
    {
      unsigned int element;
      unsigned int face; // 0-based S1..S6
      int          body;
    };

    struct Boundary
    {
      std::string  target; // node set name (upper case) or node id
      unsigned int first, last;
      double       value;
      Where        where;
    };

    struct Step
    {
      std::string  kind; // STATIC or FREQUENCY
      unsigned int n_modes = 0;
      Where        where;
    };

    struct Material
    {
      std::string name;
      bool        has_elastic = false, has_density = false;
      double      E = 0, nu = 0, rho = 0;
      Where       where;
    };

    /** The shortest text that reads back as @p v (0.1, not
     * 0.10000000000000001). */
    std::string
    fmt(const double v)
    {
      char       buffer[64];
      const auto r = std::to_chars(buffer, buffer + sizeof(buffer), v);
      return std::string(buffer, r.ptr);
    }

    std::string
    fmt3(const Point3 &v, const std::string &sep)
    {
      return fmt(v[0]) + sep + fmt(v[1]) + sep + fmt(v[2]);
    }

    /** Union-find over 0..n-1. */
    struct Partition
    {
      std::vector<unsigned int> parent;
      explicit Partition(const unsigned int n)
        : parent(n)
      {
        std::iota(parent.begin(), parent.end(), 0u);
      }
      unsigned int
      find(unsigned int i)
      {
        while (parent[i] != i)
          i = parent[i] = parent[parent[i]];
        return i;
      }
      void
      join(const unsigned int a, const unsigned int b)
      {
        parent[find(a)] = find(b);
      }
    };

    // ------------------------------------------------------------ the deck

    class Deck
    {
    public:
      explicit Deck(const std::string &file)
        : file(file)
        , shown(std::filesystem::path(file).filename().string())
      {}

      void
      read();
      DeckTranslation
      translate(const std::string &mesh_name);

    private:
      std::string file;
      /** The deck's name in messages (no folders: the same on every machine).
       */
      std::string                              shown;
      std::vector<Card>                        cards;
      std::map<long, Point3>                   nodes;
      std::vector<long>                        node_order;
      std::vector<Element>                     elements;
      std::map<long, unsigned int>             element_index;
      std::map<std::string, std::vector<long>> nsets, elsets;
      std::map<std::string, std::string>       set_spelling;
      struct Surface
      {
        bool nodal = false;
        std::vector<std::pair<unsigned int, unsigned int>>
                          faces; // element index, face
        std::vector<long> nodes;
        Where             where;
      };
      std::map<std::string, Surface> surfaces;
      std::vector<Material>          materials;
      struct Section
      {
        std::string elset, material;
        Where       where;
      };
      std::vector<Section> sections;
      struct Tie
      {
        std::string name, slave, master;
        Where       where;
      };
      std::vector<Tie>      ties;
      std::vector<Boundary> boundaries;
      struct Load
      {
        std::map<long, Point3> forces; // *CLOAD: node -> force
        // *DLOAD: pressure on faces
        std::vector<std::pair<unsigned int, unsigned int>> faces;
        double                                             pressure = 0;
        Where                                              where;
      };
      std::vector<Load> cloads, pressures;
      struct Gravity
      {
        std::string elset;
        Point3      g;
        Where       where;
      };
      std::vector<Gravity>     gravities;
      std::vector<Step>        steps;
      std::vector<std::string> notes;
      std::set<std::string>    noted_types;
      /** The nodes of the *NODE PRINT requests, in the deck's order. */
      std::vector<long> print_nodes;

      // built by translate()
      std::vector<std::string>             body_names;
      std::vector<int>                     body_section;
      std::map<FaceKey, std::vector<Face>> boundary_faces;

      std::vector<long>
      node_set(const std::string &target, const Where &w) const;
      std::vector<unsigned int>
      element_set(const std::string &target, const Where &w) const;
      void
      read_node(const Card &c);
      void
      read_element(const Card &c);
      void
      read_set(const Card &c, bool nodal);
      void
      read_surface(const Card &c);
      void
      assign_face_centres(Element &e, const Where &w) const;
      void
      make_bodies();
      std::vector<FaceKey>
      covered_faces(const std::set<long> &set,
                    const std::string    &what,
                    const Where          &w,
                    const std::string    &hint  = "",
                    std::vector<long>    *alone = nullptr) const;
    };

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
      Material                   *material = nullptr;
      Step                       *step     = nullptr;
      for (const Card &c : cards)
        {
          const std::string &k = c.keyword;
          if (k != "ELASTIC" && k != "DENSITY" && k != "EXPANSION" &&
              k != "CONDUCTIVITY" && k != "SPECIFIC HEAT")
            material = nullptr;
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
              material = &materials.back();
            }
          else if (k == "ELASTIC" || k == "DENSITY")
            {
              MESHTIE_REQUIRE(material != nullptr,
                              c.where.text() + ": *" + k +
                                " must follow a *MATERIAL (and its other "
                                "property keywords).");
              if (k == "ELASTIC")
                {
                  c.allow({"TYPE"});
                  MESHTIE_REQUIRE(
                    !c.has("TYPE") || upper(c.get("TYPE")) == "ISO" ||
                      upper(c.get("TYPE")) == "ISOTROPIC",
                    c.where.text() + ": *ELASTIC, TYPE=" + c.get("TYPE") +
                      ": meshtie's materials are isotropic (TYPE=ISO).");
                }
              else
                c.allow({});
              MESHTIE_REQUIRE(c.data.size() == 1,
                              c.where.text() + ": *" + k + " of material " +
                                material->name + " has " +
                                std::to_string(c.data.size()) +
                                " data lines; meshtie reads one " +
                                "(no temperature dependence): " +
                                (k == "ELASTIC" ? "'E, nu'." : "'density'."));
              const auto  &f = c.data[0].first;
              const Where &w = c.data[0].second;
              if (k == "ELASTIC")
                {
                  MESHTIE_REQUIRE(
                    f.size() >= 2 && f.size() <= 3,
                    w.text() + ": an *ELASTIC line is 'E, nu[, temperature]'.");
                  material->E           = number(f[0], w, "Young's modulus");
                  material->nu          = number(f[1], w, "Poisson's ratio");
                  material->has_elastic = true;
                }
              else
                {
                  MESHTIE_REQUIRE(
                    f.size() >= 1 && f.size() <= 2,
                    w.text() +
                      ": a *DENSITY line is 'density[, temperature]'.");
                  material->rho         = number(f[0], w, "density");
                  material->has_density = true;
                }
            }
          else if (k == "SOLID SECTION")
            {
              c.allow({"ELSET", "MATERIAL"});
              sections.push_back(
                {upper(c.required("ELSET")), c.required("MATERIAL"), c.where});
              if (c.data.size() > 1 ||
                  (c.data.size() == 1 && !c.data[0].first.empty() &&
                   number(c.data[0].first[0], c.data[0].second, "thickness") !=
                     1.))
                notes.push_back(
                  "Note: the data line of *SOLID SECTION (" + c.where.text() +
                  ") is a thickness for plane elements; a solid ignores it.");
            }
          else if (k == "TIE")
            {
              c.allow({"NAME", "POSITION TOLERANCE", "ADJUST", "TYPE"});
              MESHTIE_REQUIRE(
                !c.has("TYPE") ||
                  upper(c.get("TYPE")) == "SURFACE TO SURFACE" ||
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
          else if (k == "BOUNDARY")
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
                      b.last =
                        f.size() >= 3 && !f[2].empty() ?
                          static_cast<unsigned int>(
                            id(f[2], d.second, "the last degree of freedom")) :
                          b.first;
                      MESHTIE_REQUIRE(
                        b.first <= b.last && b.last <= 3,
                        d.second.text() + ": degrees of freedom " + f[1] +
                          " to " + (f.size() >= 3 ? f[2] : f[1]) +
                          ": a solid has displacements 1, 2, 3 (no rotations).");
                      if (f.size() == 4)
                        b.value =
                          number(f[3], d.second, "the prescribed displacement");
                    }
                  boundaries.push_back(b);
                }
            }
          else if (k == "CLOAD")
            {
              c.allow({"OP"});
              MESHTIE_REQUIRE(
                step != nullptr,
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
                  MESHTIE_REQUIRE(
                    dof <= 3,
                    d.second.text() + ": degree of freedom " + f[1] +
                      ": a solid takes forces 1, 2, 3 (no moments).");
                  const double v = number(f[2], d.second, "the force");
                  for (const long n : node_set(f[0], d.second))
                    {
                      auto it = l.forces.emplace(n, Point3{{0, 0, 0}}).first;
                      it->second[dof - 1] += v;
                    }
                }
              if (step->kind == "FREQUENCY")
                notes.push_back("Note: *CLOAD in a *FREQUENCY step (" +
                                c.where.text() +
                                ") is not used: natural modes take no loads.");
              else
                cloads.push_back(l);
            }
          else if (k == "DLOAD")
            {
              c.allow({"OP"});
              MESHTIE_REQUIRE(
                step != nullptr,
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
                      const double g =
                        number(f[2], d.second, "the acceleration");
                      Point3       n{{number(f[3], d.second, "the direction"),
                                      number(f[4], d.second, "the direction"),
                                      number(f[5], d.second, "the direction")}};
                      const double len = std::hypot(n[0], n[1], n[2]);
                      MESHTIE_REQUIRE(len > 0,
                                      d.second.text() +
                                        ": the direction of GRAV is zero.");
                      for (auto &x : n)
                        x *= g / len;
                      if (step->kind != "FREQUENCY")
                        gravities.push_back({upper(f[0]), n, d.second});
                      continue;
                    }
                  MESHTIE_REQUIRE(
                    f.size() == 3 && t.size() == 2 && t[0] == 'P' &&
                      t[1] >= '1' && t[1] <= '6',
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
              if (step->kind == "FREQUENCY" && !by_value.empty())
                notes.push_back("Note: *DLOAD in a *FREQUENCY step (" +
                                c.where.text() +
                                ") is not used: natural modes take no loads.");
              else
                for (auto &l : by_value)
                  pressures.push_back(l.second);
            }
          else if (k == "STEP")
            {
              c.allow({"NLGEOM", "INC", "PERTURBATION", "NAME"});
              MESHTIE_REQUIRE(
                step == nullptr,
                c.where.text() +
                  ": *STEP inside a step; close the previous one with *END STEP.");
              MESHTIE_REQUIRE(
                !c.has("NLGEOM") || upper(c.get("NLGEOM")) == "NO",
                c.where.text() +
                  ": *STEP, NLGEOM: meshtie's analyses are linear "
                  "(small displacements); remove NLGEOM.");
              steps.push_back({"", 0, c.where});
              step = &steps.back();
            }
          else if (k == "STATIC" || k == "FREQUENCY")
            {
              MESHTIE_REQUIRE(step != nullptr && step->kind.empty(),
                              c.where.text() + ": *" + k +
                                " belongs to a *STEP, one procedure per step.");
              c.allow({"SOLVER", "STORAGE", "MATRIXSTORAGE", "DIRECT"});
              step->kind = k;
              if (k == "FREQUENCY")
                {
                  MESHTIE_REQUIRE(
                    c.data.size() == 1 && !c.data[0].first.empty(),
                    c.where.text() +
                      ": *FREQUENCY needs its data line 'number of modes'.");
                  const auto &f = c.data[0].first;
                  const long  m =
                    id(f[0], c.data[0].second, "the number of modes");
                  MESHTIE_REQUIRE(m <= 1000,
                                  c.data[0].second.text() + ": " + f[0] +
                                    " modes: meshtie computes at most 1000.");
                  step->n_modes = static_cast<unsigned int>(m);
                  MESHTIE_REQUIRE(
                    f.size() < 2 || f[1].empty() ||
                      number(f[1], c.data[0].second, "the lower frequency") ==
                        0,
                    c.data[0].second.text() + ": a lower frequency bound " +
                      f[1] +
                      ": meshtie computes the lowest modes; remove the bound.");
                  if (f.size() >= 3 && !f[2].empty())
                    notes.push_back(
                      "Note: the upper frequency bound of *FREQUENCY (" +
                      c.data[0].second.text() +
                      ") is not used; meshtie computes the " + f[0] +
                      " lowest modes.");
                }
            }
          else if (k == "END STEP")
            {
              MESHTIE_REQUIRE(step != nullptr,
                              c.where.text() + ": *END STEP without a *STEP.");
              MESHTIE_REQUIRE(
                !step->kind.empty(),
                step->where.text() +
                  ": the *STEP has neither *STATIC nor *FREQUENCY; "
                  "meshtie runs those two procedures.");
              step = nullptr;
            }
          else
            throw InputError(
              c.where.text() + ": the keyword *" + k +
              " is not read by meshtie. It reads *NODE, *ELEMENT, *NSET, *ELSET, "
              "*SURFACE, *MATERIAL, *ELASTIC, *DENSITY, *SOLID SECTION, *TIE, "
              "*BOUNDARY, *CLOAD, *DLOAD, *STEP, *STATIC, *FREQUENCY, *END STEP and "
              "*INCLUDE (output requests and *HEADING are skipped); remove the "
              "keyword or model the deck without it.");
        }
      MESHTIE_REQUIRE(step == nullptr,
                      step ? step->where.text() +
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

    DeckTranslation
    Deck::translate(const std::string &mesh_name)
    {
      make_bodies();
      const unsigned int n_bodies = body_names.size();

      // face groups: named physical surfaces of the gmsh file
      struct Group
      {
        std::string          name;
        std::vector<FaceKey> faces;
      };
      std::vector<Group> group;
      std::map<std::string, unsigned int>
        group_of_use; // "NSET X", "SURFACE Y", ...
      std::map<FaceKey, unsigned int> face_group;
      std::set<std::string>           taken_names;
      const auto                      add_group = [&](const std::string          &use,
                                 std::string                 name,
                                 const std::vector<FaceKey> &faces,
                                 const Where                &w) {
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
      };
      const auto element_faces =
        [&](const std::vector<std::pair<unsigned int, unsigned int>> &ef,
            const std::string                                        &what,
            const Where                                              &w) {
          std::vector<FaceKey> faces;
          for (const auto &p : ef)
            {
              const FaceKey k = face_key(elements[p.first], p.second);
              MESHTIE_REQUIRE(boundary_faces.count(k) > 0,
                              w.text() + ": face S" +
                                std::to_string(p.second + 1) + " of element " +
                                std::to_string(elements[p.first].id) + " (" +
                                what +
                                ") is inside its body, not on its boundary.");
              faces.push_back(k);
            }
          std::sort(faces.begin(), faces.end());
          faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
          return faces;
        };
      const auto bodies_of = [&](const unsigned int g) {
        std::set<int> b;
        for (const auto &f : group[g].faces)
          for (const auto &bf : boundary_faces.at(f))
            b.insert(bf.body);
        return b;
      };

      // ties
      // (slave body, master body) in the deck's order: the slave side is the
      // deck's
      std::vector<std::pair<int, int>> pairs;
      const auto add_pair = [&](const int slave, const int master) {
        for (const auto &p : pairs)
          if ((p.first == slave && p.second == master) ||
              (p.first == master && p.second == slave))
            return;
        pairs.emplace_back(slave, master);
      };
      std::map<int, std::set<unsigned int>> contact_groups;
      const auto surface_group = [&](const std::string &name, const Tie &t) {
        const auto it = surfaces.find(name);
        MESHTIE_REQUIRE(it != surfaces.end(),
                        t.where.text() + ": the surface " + name + " of *TIE " +
                          t.name + " is not defined by a *SURFACE.");
        const Surface    &s  = it->second;
        const std::string sp = set_spelling["SURFACE " + name];
        const auto        faces =
          s.nodal ?
                   covered_faces(std::set<long>(s.nodes.begin(), s.nodes.end()),
                          "the node surface " + sp,
                          s.where) :
                   element_faces(s.faces, "surface " + sp, s.where);
        return add_group("SURFACE " + name, sp, faces, s.where);
      };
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
      // sections that share nodes: tied on their common faces
      {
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

      // supports: per node set, the prescribed components
      struct Support
      {
        unsigned int          group;
        std::array<bool, 3>   fixed{{false, false, false}};
        std::array<double, 3> value{{0, 0, 0}};
        std::string           name;
      };
      std::vector<Support>                supports;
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

      // nodal forces: per *CLOAD, the connected sets of faces they cover
      struct Force
      {
        unsigned int group;
        int          body;
        Point3       total{{0, 0, 0}};
      };
      std::vector<Force> forces;
      // nodes of a *CLOAD on no whole face of it (a node, an edge, nodes
      // inside): their nodal forces as point forces
      std::vector<std::pair<Point3, Point3>> point_forces;
      unsigned int                           point_force_cards = 0;
      std::string                            first_point_force;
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
            {
              const Face &f0 = boundary_faces.at(part.second[0])[0];
              Force       force;
              force.body = f0.body;
              // the nodes of this part not yet given to another part, and the
              // area and centroid of the part (corners: bilinear faces)
              std::set<long> mine;
              double         area = 0;
              Point3         centroid{{0, 0, 0}};
              for (const auto &k : part.second)
                {
                  const Face &f = boundary_faces.at(k)[0];
                  for (const long n : face_nodes(elements[f.element], f.face))
                    if (assigned.insert(n).second)
                      mine.insert(n);
                  std::array<Point3, 4> x;
                  for (unsigned int i = 0; i < 4; ++i)
                    x[i] = nodes.at(
                      elements[f.element].nodes[abaqus_faces[f.face][i]]);
                  Point3 d1, d2;
                  for (unsigned int d = 0; d < 3; ++d)
                    d1[d] = x[2][d] - x[0][d], d2[d] = x[3][d] - x[1][d];
                  const double a =
                    0.5 * std::hypot(d1[1] * d2[2] - d1[2] * d2[1],
                                     d1[2] * d2[0] - d1[0] * d2[2],
                                     d1[0] * d2[1] - d1[1] * d2[0]);
                  area += a;
                  for (unsigned int d = 0; d < 3; ++d)
                    centroid[d] +=
                      a * 0.25 * (x[0][d] + x[1][d] + x[2][d] + x[3][d]);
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
              const std::string name =
                "CLOAD_" + std::to_string(forces.size() + 1);
              MESHTIE_REQUIRE(
                total > 1e-6 * magnitude,
                l.where.text() + ": the nodal forces of this *CLOAD on " +
                  std::to_string(part.second.size()) + " faces of body " +
                  body_names[force.body] +
                  " sum to zero (a couple or a self-balanced "
                  "load); meshtie applies nodal forces as the uniform traction of their "
                  "total and cannot apply this one. Use *DLOAD pressure.");
              const double m = std::hypot(moment[0], moment[1], moment[2]) /
                               (total * std::max(size, 1e-300));
              if (m > 1e-2)
                notes.push_back(
                  "Warning: the nodal forces of the *CLOAD at " +
                  l.where.text() + " on " + std::to_string(part.second.size()) +
                  " faces of body " + body_names[force.body] + " (" + name +
                  ") are applied as the uniform "
                  "traction of their total (" +
                  fmt3(force.total, ", ") +
                  "); their moment about the faces' centroid is " +
                  std::to_string(m) +
                  " x total x size, which a uniform traction does "
                  "not have: near the load the answer differs, far from it not (Saint-"
                  "Venant). Use *DLOAD pressure or a traction for a distributed load.");
              force.group = add_group("CLOAD " + std::to_string(c) + " " +
                                        std::to_string(part.first),
                                      name,
                                      part.second,
                                      l.where);
              forces.push_back(force);
            }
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
      // pressures
      std::vector<std::pair<unsigned int, double>> pressure_groups;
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
      // gravity: the whole model, or whole bodies
      Point3                gravity{{0, 0, 0}};
      std::map<int, Point3> body_gravity;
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

      // ----- the gmsh file: every body with its own copy of the nodes it
      // shares with another (deal.II reads the whole file at once, and a face
      // between two volumes that share its nodes is an inner face with no
      // boundary id)
      DeckTranslation               out;
      std::map<long, std::set<int>> users;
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
      std::vector<std::set<unsigned int>> body_orders(n_bodies);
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
            for (const auto &ge : gmsh_edges)
              for (unsigned int k = 0; k < 12; ++k)
                if ((abaqus_edges[k][0] == ge[0] &&
                     abaqus_edges[k][1] == ge[1]) ||
                    (abaqus_edges[k][0] == ge[1] &&
                     abaqus_edges[k][1] == ge[0]))
                  msh << ' ' << node_number(e.body, e.nodes[8 + k]);
          if (e.n_nodes == 27)
            {
              for (const auto &gf : gmsh_faces)
                for (unsigned int f = 0; f < 6; ++f)
                  if (std::is_permutation(gf, gf + 4, abaqus_faces[f]))
                    msh << ' ' << node_number(e.body, e.face_centre[f]);
              msh << ' ' << node_number(e.body, e.nodes[26]);
            }
          msh << '\n';
        }
      msh << "$EndElements\n";
      out.mesh = msh.str();

      // ----- the parameters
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
              Point3 f   = body_gravity[b];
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
      out.parameters = prm.str();
      out.notes      = notes;
      std::stable_sort(out.notes.begin(),
                       out.notes.end(),
                       [](const std::string &a, const std::string &b) {
                         return a.rfind("Warning", 0) == 0 &&
                                b.rfind("Warning", 0) != 0;
                       });
      out.n_nodes    = users.size();
      out.n_elements = elements.size();
      out.n_bodies   = n_bodies;
      out.n_ties     = ties.size();
      return out;
    }
  } // namespace

  bool
  is_abaqus_deck(const std::string &file_name)
  {
    return file_name.size() > 4 &&
           upper(file_name.substr(file_name.size() - 4)) == ".INP";
  }

  DeckTranslation
  translate_abaqus_deck(const std::string &file_name,
                        const std::string &mesh_name)
  {
    Deck deck(file_name);
    deck.read();
    return deck.translate(mesh_name);
  }
} // namespace meshtie
