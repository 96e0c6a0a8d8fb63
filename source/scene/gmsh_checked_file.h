/**
 * The gmsh file checked line by line (internal to source/scene/gmsh_*.cc;
 * the rest of meshtie sees meshtie/scene/gmsh_reader.h): the checked file
 * (its first-order text in pieces that each body's physical groups decide),
 * and the Checker that reads it section by section (gmsh_check.cc,
 * gmsh_check_elements.cc).
 */
#ifndef meshtie_scene_gmsh_checked_file_h
#define meshtie_scene_gmsh_checked_file_h

#include <meshtie/scene/gmsh_reader.h>

#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace meshtie
{
  /** A gmsh file read and checked, not yet lowered for a body. */
  struct CheckedGmshFile
  {
    std::string file_name;
    /** How the file came to be ASCII 4.1, for the messages ("" when it was). */
    std::string converted;
    /** $PhysicalNames: (dim, tag) -> name. */
    std::map<std::pair<int, int>, std::string> physical_names;
    /**
     * An entity in several physical groups (format 4.1: an $Entities line;
     * 2.2: an element written once per group): its dimension, what it is for
     * the messages, its groups.
     */
    struct Choice
    {
      int              dim;
      std::string      entity;
      std::vector<int> tags;
    };
    std::vector<Choice> choices;
    /** The first-order text in pieces: fixed text, or text a choice decides. */
    struct Piece
    {
      enum class Kind
      {
        fixed,       // text, as it is
        entity_line, // text, "1 <chosen tag>", suffix
        copy         // text (one element line) if physical is the chosen tag
      };
      Kind        kind = Kind::fixed;
      std::string text, suffix;
      int         choice = -1, physical = -1;
      /** The second-order hexahedra that come with this piece's text. */
      std::size_t hex_begin = 0, hex_end = 0;
    };
    std::vector<Piece>                 pieces;
    std::vector<std::vector<Point<3>>> hexes;
    std::vector<int>                   hex_types;
  };

  namespace gmsh_check
  {
    /** What a gmsh element type becomes at first order. */
    struct Lowering
    {
      int type;    // the first-order type
      int corners; // nodes kept
      int nodes;   // nodes of the element
    };

    /** The first-order form of gmsh element @p type; false for types meshtie
     * does not read (third order and up). */
    bool
    lowering(const int type, Lowering &l);

    /** The InputError of a gmsh file that cannot be read: @p what (the body),
     * the file, how it was converted, @p why. */
    [[noreturn]] void
    fail_reading(const std::string &what,
                 const std::string &file_name,
                 const std::string &converted,
                 const std::string &why);

    /** Reads and checks one gmsh file (formats 2.2 and 4.1 as they are, the
     * others through the gmsh library) into a CheckedGmshFile. */
    class Checker
    {
    public:
      Checker(const std::string &file_name, const std::string &what);

      std::shared_ptr<const CheckedGmshFile>
      check();

    private:
      const std::string file_name, what;
      /** How the file came to be ASCII 4.1, for the messages ("" when it
       * was). */
      std::string              converted;
      std::vector<std::string> lines;
      /** The next line to read; while a line is read, its (1-based) number.
       */
      std::size_t                      i       = 0;
      double                           version = 0;
      std::shared_ptr<CheckedGmshFile> checked;
      /** The first-order text since the last piece. */
      std::ostringstream                 out;
      std::unordered_map<long, Point<3>> nodes;
      std::vector<std::vector<long>>     hex_node_tags;
      std::vector<int>                   hex_types;
      /** The hexahedra recorded up to the last piece. */
      std::size_t hexes_flushed = 0;
      /** The section open, and the line that opened it. */
      std::string open_section;
      std::size_t opened_at = 0;

      /** The file's lines (gzip refused; binary files and other versions
       * converted by the gmsh library). */
      void
      read_lines();
      [[noreturn]] void
      fail(const std::string &why) const;
      /** The numbers of a line, every word of it a whole finite number (a
       * word that is not, '1e999', '0.5x', 'nan', is a broken file: deal.II's
       * own reader would stop there and read garbage after it). */
      std::vector<double>
      numbers(const std::string &line) const;
      /** A node, once: a tag defined twice is a broken file (which
       * position?). */
      void
      add_node(double tag, const Point<3> &x);
      /** A count of the file (nodes, elements, blocks, tags): a whole number
       * that the lines left can hold (a negative or huge count is a broken
       * file, not a request for memory). */
      long
      count(double x, const std::string &name, std::size_t at_most) const;
      std::size_t
      lines_left() const;
      /** Tags, types and node references: whole numbers deal.II's reader can
       * hold in an int (1e20 made it write past its arrays). */
      void
      whole(const std::vector<double> &v,
            std::size_t                from,
            std::size_t                to,
            const std::string         &l,
            const std::string         &what_) const;
      const std::string &
      next();
      /** The text written so far becomes a fixed piece, with the hexahedra
       * recorded since the last piece. */
      void
      flush();
      /** Every $Section closed by its $EndSection before the next one opens
       * (deal.II's reader hung on a section that was not). */
      void
      track_section(const std::string &line);

      void
      read_mesh_format(const std::string &line);
      void
      read_physical_names(const std::string &line);
      void
      read_entities(const std::string &line);
      void
      read_nodes(const std::string &line);
      void
      read_nodes_22(const std::vector<double> &hv);
      void
      read_node_blocks(const std::string &h, const std::vector<double> &hv);

      // gmsh_check_elements.cc
      void
      read_elements(const std::string &line);
      void
      read_elements_22(const std::string &h, const std::vector<double> &hv);
      void
      read_element_blocks(const std::string &h, const std::vector<double> &hv);
      Lowering
      lower(int type) const;
      /** Every node an element names must be in $Nodes (deal.II's reader
       * crashed on a corner that was not). */
      void
      known(const std::vector<double> &v,
            std::size_t                first,
            unsigned int               n,
            const std::string         &l) const;
      /** The nodes of a second-order hexahedron, for its geometry. */
      void
      record(int type, const std::vector<double> &v, std::size_t first);

      /** The nodes of the second-order hexahedra. */
      void
      finish();
    };
  } // namespace gmsh_check
} // namespace meshtie

#endif
