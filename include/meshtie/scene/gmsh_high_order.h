/**
 * Second-order gmsh meshes (hex27 and hex20, with quad9/quad8 and line3
 * boundary elements): deal.II 9.4's reader takes first-order elements only,
 * so the file is read by read_gmsh_file (gmsh_reader.h), handed to GridIn as
 * the first-order mesh of its corner nodes, and the positions of the other
 * nodes are kept to define the cell geometry: the curved position of a point of
 * a coarse cell is the gmsh element's own interpolation (triquadratic for
 * hex27, serendipity for hex20) of its nodes, evaluated by the body's
 * MappingQCache.
 */
#ifndef meshtie_scene_gmsh_high_order_h
#define meshtie_scene_gmsh_high_order_h

#include <deal.II/base/point.h>

#include <deal.II/grid/tria.h>

#include <meshtie/scene/gmsh_reader.h>

#include <array>
#include <set>
#include <string>
#include <vector>

namespace meshtie
{
  using namespace dealii;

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
    initialize(const Triangulation<3> &coarse,
               const GmshFile         &file,
               const std::string      &what);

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

    /** The positions of the unit points @p xi of @p cell (any level), through
     * its coarse ancestor. */
    std::vector<Point<3>>
    positions(const Triangulation<3>::cell_iterator &cell,
              const std::vector<Point<3>>           &xi) const;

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
      Point<3>                             eta0;
      std::array<std::array<double, 3>, 3> A{};
      /** Trilinear fallback: the 8 vertices of the cell (deal.II order). */
      std::array<Point<3>, 8> vertices;
    };
    std::vector<Cell> cells;
    int               type = 0;

    /**
     * Two cells that share a face by its corners must describe it alike:
     * second-order nodes of the face that differ (a crack written with the
     * corners shared, a file edited by hand) would leave a gap or an overlap
     * inside the body while its displacement stays continuous. Throws an
     * InputError naming the cells.
     */
    void
    check_shared_faces(const Triangulation<3> &coarse,
                       const std::string      &what) const;
  };
} // namespace meshtie

#endif
