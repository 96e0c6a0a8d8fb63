/**
 * Checks of a body's mesh before any heavy work, with the problem named in
 * the user's terms: nodes at the same position that are not shared (the cells
 * around them are not connected), disconnected pieces, and cells whose
 * Jacobian is not positive (inverted or tangled) or nearly zero (degenerate)
 * at the quadrature points of the geometry mapping; boundary ids named in
 * the parameters that the mesh does not have.
 */
#ifndef meshtie_scene_mesh_check_h
#define meshtie_scene_mesh_check_h

#include <deal.II/fe/mapping.h>

#include <deal.II/grid/tria.h>

#include <string>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  /**
   * Check the coarse mesh of body @p name (the same on every rank) and return
   * the piece of every coarse cell: cells that share a vertex belong to the
   * same piece. Throws InputError for nodes at the same position (within
   * 1e-8 of the smallest cell) that the cells do not share. @p source names
   * where the mesh came from, for the message.
   */
  std::vector<unsigned int>
  coarse_mesh_pieces(const Triangulation<3> &coarse,
                     const std::string      &name,
                     const std::string      &source);

  /** What the geometry check of the active cells found (all ranks). */
  struct CellGeometryReport
  {
    unsigned long long inverted = 0, degenerate = 0;
    /** Smallest scaled Jacobian det J / (|J_1| |J_2| |J_3|) over the quadrature
     * points. */
    double min_scaled_jacobian = 1;
    /** Centre of the worst cell (rank 0 knows it). */
    Point<3> worst;
    /** The shortest cell edge (distance of two vertices) over the extent of
     * the body (its bounding box's longest side), and the centre of that cell.
     */
    double   thinnest = 1;
    Point<3> thinnest_at;
  };

  /**
   * Evaluate the Jacobian of @p mapping at Gauss points (and the vertices)
   * of every locally owned active cell of @p tria. Collective; throws
   * InputError (on every rank) for inverted or degenerate cells.
   */
  CellGeometryReport
  check_cell_geometry(const Triangulation<3> &tria,
                      const Mapping<3>       &mapping,
                      const unsigned int      mapping_degree,
                      const std::string      &name,
                      const MPI_Comm          comm);

  /**
   * Every boundary id in @p named must be one of the mesh's @p ids; otherwise
   * an InputError "<subject> no boundary id N; its boundary ids are ... .
   * <fix>", @p subject naming who asks for it ("Body 'b', condition 'c': the
   * mesh has").
   */
  void
  require_boundary_ids(const std::vector<types::boundary_id> &ids,
                       const std::vector<types::boundary_id> &named,
                       const std::string                     &subject,
                       const std::string                     &fix);
} // namespace meshtie

#endif
