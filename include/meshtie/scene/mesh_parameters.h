/**
 * Subsection `Body <name>/Mesh`: where a body's hexahedral mesh comes from
 * (generated box, cylinder, tube, or a gmsh file), its refinement, grading
 * and local refinement, and the names of its boundaries. Used by Body.
 */
#ifndef meshtie_scene_mesh_parameters_h
#define meshtie_scene_mesh_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/base/types.h>

#include <array>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  /** Subsection `Body <name>/Mesh`: where the body's hexahedral mesh comes
   * from. */
  struct MeshParameters
  {
    enum class Source
    {
      box,
      cylinder,
      tube,
      gmsh
    };
    Source                      source = Source::box;
    Point<3>                    lower_corner, upper_corner;
    std::array<unsigned int, 3> subdivisions{{1, 1, 1}};
    double       radius = 1, length = 1, inner_radius = 0.5, outer_radius = 1;
    unsigned int n_axial_cells = 0, n_radial_cells = 0;
    /** Tube only: `Sector angle` in degrees (360: the whole tube). */
    double      sector_angle = 360;
    std::string file_name;
    /**
     * Gmsh only: `Physical volume`, the name or tag of the physical volume
     * whose cells make the body (empty: every cell of the file).
     */
    std::string physical_volume;
    /**
     * Set by 'Bodies from file' (not an entry): every named physical volume
     * of the file is a body, so cells of an unnamed one are an error, not
     * left out.
     */
    bool every_volume_a_body = false;
    /**
     * Set by the run (not entries), gmsh only: the physical volumes of this
     * file that are bodies of the run, and the physical surfaces this body's
     * conditions, contact surfaces and local refinement name. An entity of
     * the file in several physical groups is read with the one of these it is
     * in (read_gmsh_file, GmshGroups).
     */
    std::set<int> run_volume_tags, used_surface_tags;
    unsigned int  global_refinements = 0;
    /** `Distortion`: random interior vertex shift, fraction of the cell size.
     */
    double distortion = 0;
    /**
     * `Grading`, e.g. "x0: 0.1; z1: 0.5" for a box, "x0: 0.1" for a cylinder
     * (its ends), "bottom: 0.2" for a tube (empty: uniform cells).
     */
    std::string grading;
    /**
     * `Local refinement`, e.g. "x0: 2; clamp: 1": cells touching the named
     * boundary (a name of boundary_names() or an id) refined that many times.
     */
    std::string local_refinement;
    /** The parsed `Local refinement`: (boundary id, levels), checked. */
    std::vector<std::pair<types::boundary_id, unsigned int>>
    refinement_toward() const;

    /**
     * Box only: the cell sizes along x, y and z (they sum to the box's edges):
     * uniform, or shrinking geometrically toward the faces 'Grading' names.
     */
    std::vector<std::vector<double>>
    box_step_sizes() const;
    /**
     * Box only: the parsed 'Grading', the ratio per face x0, x1, y0, y1, z0, z1
     * (0 where a face is not graded), checked against 'Subdivisions'.
     */
    std::array<double, 6>
    box_grading() const;
    /** The 'Grading' text of @p ratio (faces with ratio 0 left out). */
    static std::string
    box_grading_text(const std::array<double, 6> &ratio);
    /**
     * Cylinder and tube: the @p n + 1 positions along the axis of the cell
     * layers from @p first to @p last, graded toward the ends 'Grading' names.
     */
    std::vector<double>
    axial_positions(const double       first,
                    const double       last,
                    const unsigned int n) const;

    /**
     * The names of the boundary ids: x0, x1, y0, y1, z0, z1 of a box; hull,
     * x0, x1 of a cylinder; inner, outer, bottom, top, cut0, cut1 of a tube;
     * the physical surface names of a gmsh file ($PhysicalNames, dimension 2).
     */
    std::map<std::string, types::boundary_id>
    boundary_names() const;
    /** Gmsh only: the physical names of dimension @p dim in the file's header.
     */
    std::map<std::string, int>
    gmsh_physical_names(const int dim) const;
    /**
     * Gmsh only: the tag of the selected physical volume, -1 for none; a name
     * that the file does not have is an InputError naming the ones it has.
     */
    int
    physical_volume_tag(const std::string &body) const;
    static void
    declare_parameters(ParameterHandler &prm);
    void
    parse_parameters(ParameterHandler &prm);
    void
    check(const std::string &body) const;
  };
} // namespace meshtie

#endif
