/**
 * Rigid-body motions of the assembly: the near-null space handed to ML, and
 * the check, before any solve, that every independently moving group of
 * bodies is held against all six rigid motions by its Dirichlet conditions.
 */
#ifndef meshtie_system_rigid_modes_h
#define meshtie_system_rigid_modes_h

#include <meshtie/system/elastic_system.h>

#include <array>
#include <string>
#include <vector>

class Epetra_MultiVector;

namespace meshtie
{
  /**
   * The value of rigid mode @p mode (0-2 translations x, y, z; 3-5 rotations
   * about x, y, z through @p centre, scaled by 1/@p length) in displacement
   * component @p component at point @p p.
   */
  double
  rigid_mode_value(const unsigned int mode,
                   const unsigned int component,
                   const Point<3>    &p,
                   const Point<3>    &centre,
                   const double       length);

  /** Centre and size of the whole assembly (bounding box over all bodies). */
  std::pair<Point<3>, double>
  assembly_extent(const ElasticSystem &system);

  /**
   * Fill @p modes (six vectors on the matrix row map) with the rigid-body
   * modes at the owned DoFs. With @p translations_only, the last three are
   * zero.
   */
  void
  fill_rigid_body_modes(const ElasticSystem &system, Epetra_MultiVector &modes);

  /** A group of bodies that moves as one, and the rigid motions it is free to
   * make. */
  struct UnsupportedGroup
  {
    std::vector<unsigned int> bodies;
    /** The (body, piece) units of the group; pieces matter where a body has
     * several. */
    std::vector<std::pair<unsigned int, unsigned int>> pieces;
    /** Descriptions such as "translation y" or "rotation about z". */
    std::vector<std::string> free_modes;
    /** The same motions as combinations of the six rigid_mode_value() modes. */
    std::vector<std::array<double, 6>> free_mode_coefficients;
    /** Centre and size of the group (the rotations' origin and length scale).
     */
    Point<3> centre;
    double   size = 1;
  };

  /**
   * Group the connected pieces of all bodies (Body::n_pieces) that @p links
   * join (ties: slave body, slave piece, master body, master piece) and find,
   * per group, the rigid motions that the Dirichlet constraints do not
   * suppress. Collective. Returns only the groups that are not held.
   */
  std::vector<UnsupportedGroup>
  find_unsupported_groups(
    const ElasticSystem                            &system,
    const std::vector<std::array<unsigned int, 4>> &links);

  /**
   * The free rigid motions of @p groups as vectors of the system (owned
   * entries; constrained entries 0, as the eigen-solver's vectors have
   * them). Whether the ties reproduce a motion is for the caller to check.
   */
  std::vector<TrilinosWrappers::MPI::Vector>
  free_rigid_motions(const ElasticSystem                 &system,
                     const std::vector<UnsupportedGroup> &groups);
} // namespace meshtie

#endif
