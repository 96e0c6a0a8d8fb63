/**
 * The CalculiX/Abaqus deck reader's own model (internal to
 * source/scene/abaqus_*.cc; the rest of meshtie sees
 * meshtie/scene/abaqus_deck.h only): the cards of a deck, the value and
 * topology helpers, and the Deck that reads the cards
 * (abaqus_deck_read.cc), turns them into bodies, face groups, supports, loads
 * and ties (abaqus_deck_translate.cc) and writes the gmsh file and the
 * parameter text (abaqus_deck_write.cc).
 */
#ifndef meshtie_scene_abaqus_deck_model_h
#define meshtie_scene_abaqus_deck_model_h

#include <meshtie/base/exceptions.h>
#include <meshtie/scene/abaqus_deck.h>

#include <array>
#include <filesystem>
#include <map>
#include <numeric>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "gmsh_topology.h"

namespace meshtie
{
  namespace abaqus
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
    upper(std::string s);

    std::string
    trim(const std::string &s);

    /** Upper case, inner white space collapsed to one blank ('SOLID  SECTION').
     */
    std::string
    normalized(const std::string &s);

    /** The comma-separated fields of @p line, trimmed, trailing empty ones
     * dropped. */
    std::vector<std::string>
    split_commas(const std::string &line);

    /** The cards of @p file and of its *INCLUDE files, in order; @p stack
     * holds the including files (cycles and depth are refused). */
    void
    read_cards(const std::string        &file,
               std::vector<Card>        &cards,
               std::vector<std::string> &stack);

    /** @p s as a finite number (Fortran exponents too), or an InputError
     * naming @p what at @p w. */
    double
    number(const std::string &s, const Where &w, const std::string &what);

    bool
    is_integer(const std::string &s);

    /** @p s as a positive integer of at most 12 digits, or an InputError. */
    long
    id(const std::string &s, const Where &w, const std::string &what);

    // ------------------------------------------------------------ elements

    // Abaqus/CalculiX hexahedra (0-based): corners 0-7 as gmsh; mid-edge
    // nodes 8-19 on these edges; faces S1..S6 by their corners.
    inline constexpr int abaqus_edges[12][2] = {{0, 1},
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
    inline constexpr int abaqus_faces[6][4]  = {{0, 1, 2, 3},
                                                {4, 7, 6, 5},
                                                {0, 4, 5, 1},
                                                {1, 5, 6, 2},
                                                {2, 6, 7, 3},
                                                {3, 7, 4, 0}};
    using Point3                             = std::array<double, 3>;
    using FaceKey                            = std::array<long, 4>;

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
    face_nodes(const Element &e, const unsigned int f);

    /** The sorted corner nodes of face @p f of @p e: the same for both
     * elements of a face. */
    FaceKey
    face_key(const Element &e, const unsigned int f);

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
    fmt(const double v);

    std::string
    fmt3(const Point3 &v, const std::string &sep);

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

      // while read() runs: the material whose property cards follow, the
      // open step
      Material *current_material = nullptr;
      Step     *current_step     = nullptr;

      // built by translate(): bodies, their boundary faces
      std::vector<std::string>             body_names;
      std::vector<int>                     body_section;
      std::map<FaceKey, std::vector<Face>> boundary_faces;
      /** A named physical surface of the gmsh file. */
      struct Group
      {
        std::string          name;
        std::vector<FaceKey> faces;
      };
      std::vector<Group>                  group;
      std::map<std::string, unsigned int> group_of_use; // "NSET X", ...
      std::map<FaceKey, unsigned int>     face_group;
      std::set<std::string>               taken_names;
      /** (slave body, master body) in the deck's order: the slave side is
       * the deck's. */
      std::vector<std::pair<int, int>>      pairs;
      std::map<int, std::set<unsigned int>> contact_groups;
      /** Per node set of *BOUNDARY, the prescribed components. */
      struct Support
      {
        unsigned int          group;
        std::array<bool, 3>   fixed{{false, false, false}};
        std::array<double, 3> value{{0, 0, 0}};
        std::string           name;
      };
      std::vector<Support> supports;
      /** Per *CLOAD, the connected sets of faces they cover, with their total
       * force. */
      struct Force
      {
        unsigned int group;
        int          body;
        Point3       total{{0, 0, 0}};
      };
      std::vector<Force> forces;
      /** Nodes of a *CLOAD on no whole face of it (a node, an edge, nodes
       * inside): their nodal forces as point forces (position, force). */
      std::vector<std::pair<Point3, Point3>>       point_forces;
      std::vector<std::pair<unsigned int, double>> pressure_groups;
      Point3                                       gravity{{0, 0, 0}};
      std::map<int, Point3>                        body_gravity;
      // built by write_mesh(): the bodies each node is in, each body's
      // element node counts
      std::map<long, std::set<int>>       users;
      std::vector<std::set<unsigned int>> body_orders;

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
      read_material(const Card &c);
      void
      read_property(const Card &c);
      void
      read_section(const Card &c);
      void
      read_tie(const Card &c);
      void
      read_boundary(const Card &c);
      void
      read_cload(const Card &c);
      void
      read_dload(const Card &c);
      void
      read_step(const Card &c);
      void
      read_procedure(const Card &c);
      void
      end_step(const Card &c);

      void
      make_bodies();
      /** The group used as @p use ("NSET X", "SURFACE Y", ...), made on first
       * use from @p faces under @p name (made unique and file-safe); a face
       * in two groups is refused. */
      unsigned int
      add_group(const std::string          &use,
                std::string                 name,
                const std::vector<FaceKey> &faces,
                const Where                &w);
      /** The boundary faces of the (element, face) pairs @p ef, each once. */
      std::vector<FaceKey>
      element_faces(
        const std::vector<std::pair<unsigned int, unsigned int>> &ef,
        const std::string                                        &what,
        const Where                                              &w) const;
      /** The bodies that have faces in group @p g. */
      std::set<int>
      bodies_of(unsigned int g) const;
      void
      add_pair(int slave, int master);
      unsigned int
      surface_group(const std::string &name, const Tie &t);
      void
      collect_ties();
      void
      collect_supports();
      void
      collect_forces();
      void
      add_force(const Load                 &l,
                unsigned int                c,
                unsigned int                part_id,
                const std::vector<FaceKey> &part,
                std::set<long>             &assigned);
      void
      collect_pressures();
      void
      collect_gravity();
      std::string
      write_mesh();
      std::string
      write_parameters(const std::string &mesh_name);
      void
      write_body(unsigned int                  b,
                 const std::set<unsigned int> &orders,
                 std::ostream                 &prm) const;
      void
      write_contact(std::ostream &prm) const;
      std::vector<FaceKey>
      covered_faces(const std::set<long> &set,
                    const std::string    &what,
                    const Where          &w,
                    const std::string    &hint  = "",
                    std::vector<long>    *alone = nullptr) const;
    };

  } // namespace abaqus
} // namespace meshtie

#endif
