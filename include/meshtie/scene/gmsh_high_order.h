/**
 * Second-order gmsh meshes (hex27 and hex20, with quad9/quad8 and line3
 * boundary elements): deal.II 9.4's reader takes first-order elements only,
 * so the file is read here, handed to GridIn as the first-order mesh of its
 * corner nodes, and the positions of the other nodes are kept to define the
 * cell geometry: the curved position of a point of a coarse cell is the
 * gmsh element's own interpolation (triquadratic for hex27, serendipity for
 * hex20) of its nodes, evaluated by the body's MappingQCache.
 */
#ifndef meshtie_scene_gmsh_high_order_h
#define meshtie_scene_gmsh_high_order_h

#include <deal.II/base/point.h>
#include <deal.II/grid/tria.h>

#include <array>
#include <set>
#include <string>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  /** A gmsh file, with its second-order elements lowered to first order. */
  struct GmshFile
  {
    /** The file's text with every element reduced to its corner nodes. */
    std::string first_order_text;
    /** Nodes of the second-order hexahedra, in gmsh's order (27 or 20 each). */
    std::vector<std::vector<Point<3>>> high_order_hexes;
    /** gmsh element type of each of those hexahedra: 12 (hex27) or 17 (hex20). */
    std::vector<int> hex_types;
  };

  /**
   * The physical groups a body reads a gmsh file with. gmsh lets an entity be
   * in several physical groups (format 4.1: several physical tags on its
   * $Entities line; format 2.2: the element written once per group), deal.II
   * gives a cell one material id and a face one boundary id: the entity is
   * read with the one of its groups the run uses, so that every name finds
   * it, and two groups the run uses on one entity are an error.
   */
  struct GmshGroups
  {
    /** Physical volumes that are bodies of the run. */
    std::set<int> volumes;
    /** Physical surfaces this body's conditions, contact surfaces and local refinement name. */
    std::set<int> surfaces;
  };

  /**
   * Read an ASCII gmsh file (format 2.2 or 4.1). Elements of order above two
   * and binary files are refused with an InputError naming @p what; an entity
   * in several physical groups is read with the one of @p groups.
   */
  GmshFile
  read_gmsh_file(const std::string &file_name,
                 const std::string &what,
                 const GmshGroups & groups = GmshGroups());

  /**
   * The curved geometry of the coarse cells of a mesh read from a
   * second-order gmsh file.
   */
  class HighOrderGeometry
  {
  public:
    /**
     * Match the coarse cells of @p coarse (the mesh GridIn made of the
     * corner nodes) with the hexahedra of @p file by their corners; a cell
     * without a second-order element stays trilinear. Throws an InputError
     * naming @p what when a node lies far from where its element's corners
     * put it (a node order that is not gmsh's, or a tangled element).
     */
    void
    initialize(const Triangulation<3> &coarse, const GmshFile &file, const std::string &what);

    bool
    empty() const
    {
      return cells.empty();
    }

    /** Apply @p map to every node (the body's Transform). */
    template <typename Map>
    void
    transform(const Map &map)
    {
      for (auto &c : cells)
        {
          for (auto &x : c.nodes)
            x = map(x);
          for (auto &x : c.vertices)
            x = map(x);
        }
    }

    /**
     * The position of the point of unit coordinates @p xi (deal.II's
     * reference cell of coarse cell @p coarse_index).
     */
    Point<3>
    position(const unsigned int coarse_index, const Point<3> &xi) const;

    /** The positions of the unit points @p xi of @p cell (any level), through its coarse ancestor. */
    std::vector<Point<3>>
    positions(const Triangulation<3>::cell_iterator &cell, const std::vector<Point<3>> &xi) const;

    /** "hex27", "hex20" or "hex27 and hex20". */
    std::string
    element_name() const
    {
      return type == 12 ? "hex27" : type == 17 ? "hex20" : "hex27 and hex20";
    }

  private:
    struct Cell
    {
      bool                  curved = false;
      std::vector<Point<3>> nodes; // gmsh order
      /** gmsh reference coordinates eta = eta0 + A xi of deal.II's xi. */
      Point<3>                           eta0;
      std::array<std::array<double, 3>, 3> A{};
      /** Trilinear fallback: the 8 vertices of the cell (deal.II order). */
      std::array<Point<3>, 8> vertices;
    };
    std::vector<Cell> cells;
    int               type = 0;
  };
} // namespace meshtie

#endif
