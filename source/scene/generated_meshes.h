/**
 * The meshes meshtie generates (private to scene/; body.cc builds a body's
 * coarse mesh with them): a box (graded or not), a solid cylinder, a tube or
 * a sector of one, with their boundary ids, and the axial grading of
 * cylinders and tubes.
 */
#ifndef meshtie_scene_generated_meshes_h
#define meshtie_scene_generated_meshes_h

#include <deal.II/grid/tria.h>

#include <meshtie/scene/mesh_parameters.h>

namespace meshtie
{
  using namespace dealii;

  /** The box of @p m: colorized ids 0..5 (x0, x1, y0, y1, z0, z1). */
  void
  make_box(const MeshParameters &m, Triangulation<3> &coarse);

  /** The solid cylinder of @p m along x, centred at the origin. */
  void
  make_cylinder(const MeshParameters &m, Triangulation<3> &coarse);

  /** The tube of @p m along z from z = 0 (ids 0 inner, 1 outer, 2 z = 0,
   * 3 z = L; a sector below 360 degrees also 4 theta = 0, 5 theta = angle).
   */
  void
  make_tube(const MeshParameters &m, Triangulation<3> &coarse);

  /** A cylinder's or tube's layers of vertices (uniform as generated) moved
   * to the graded positions along its axis. */
  void
  grade_along_axis(const MeshParameters &m, Triangulation<3> &coarse);
} // namespace meshtie

#endif
