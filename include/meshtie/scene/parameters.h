/**
 * The scene and run parameters of meshtie, read from one ParameterHandler
 * file. Bodies, materials and the boundary conditions of each body are
 * named lists (`set Bodies = frame, panel` then `subsection Body frame`),
 * declared after a cheap pre-scan of the file. Every struct declares, parses
 * and checks its own subsection; Parameters::check() holds the checks that
 * involve several objects.
 */
#ifndef meshtie_scene_parameters_h
#define meshtie_scene_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/base/types.h>

#include <meshtie/output/output_parameters.h>
#include <meshtie/scene/transform.h>
#include <meshtie/solvers/solver_parameters.h>
#include <meshtie/ties/contact_parameters.h>

#include <array>
#include <memory>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace dealii
{
  template <int dim>
  class FunctionParser;
}

namespace meshtie
{
  using namespace dealii;

  /**
   * A FunctionParser of x, y, z (and the constant pi) for @p expression
   * (components separated by semicolons), with fourth-order differences of
   * step @p h for gradients (give a step relative to the scene's size when the
   * gradient is used: see ExactSolution).
   */
  std::unique_ptr<FunctionParser<3>> make_function(const std::string &expression,
                                                   const unsigned int n_components,
                                                   const double       h = 1e-3);

  /** Subsection `Material <name>`: isotropic linear elastic material. */
  struct MaterialParameters
  {
    std::string name;
    /** `Young's modulus`, in units of stress (consistent units). */
    double youngs_modulus = 0;
    /** `Poisson's ratio`, dimensionless, in (-1, 0.5). */
    double poissons_ratio = 0;
    /** `Density`, mass per volume; used by gravity loads. */
    double density = 0;
    /**
     * `Formulation`: the pure displacement formulation, or the mixed u-p one
     * (the dilatation of every cell projected on P_{p-1}, discontinuous:
     * free of volumetric locking, and solved as a saddle point by the
     * iterative solver); automatic: mixed for nu > 0.49.
     */
    enum class Formulation
    {
      automatic,
      displacement,
      mixed
    };
    Formulation formulation = Formulation::automatic;

    static void declare_parameters(ParameterHandler &prm);
    void        parse_parameters(ParameterHandler &prm);
    void        check() const;

    /** Lame's first parameter. */
    double lambda() const;
    /** Shear modulus. */
    double mu() const;
    /** Whether the mixed u-p formulation is used ('Formulation', automatic: nu > 0.49). */
    bool mixed() const;
  };

  /** Subsection `Body <name>/Mesh`: where the body's hexahedral mesh comes from. */
  struct MeshParameters
  {
    enum class Source
    {
      box,
      cylinder,
      tube,
      gmsh
    };
    Source                    source = Source::box;
    Point<3>                  lower_corner, upper_corner;
    std::array<unsigned int, 3> subdivisions{{1, 1, 1}};
    double                    radius = 1, length = 1, inner_radius = 0.5,
           outer_radius = 1;
    unsigned int n_axial_cells = 0, n_radial_cells = 0;
    /** Tube only: `Sector angle` in degrees (360: the whole tube). */
    double sector_angle = 360;
    std::string  file_name;
    /**
     * Gmsh only: `Physical volume`, the name or tag of the physical volume
     * whose cells make the body (empty: every cell of the file).
     */
    std::string  physical_volume;
    unsigned int global_refinements = 0;
    /** `Distortion`: random interior vertex shift, fraction of the cell size. */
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
    std::vector<std::pair<types::boundary_id, unsigned int>> refinement_toward() const;

    /**
     * Box only: the cell sizes along x, y and z (they sum to the box's edges):
     * uniform, or shrinking geometrically toward the faces 'Grading' names.
     */
    std::vector<std::vector<double>> box_step_sizes() const;
    /**
     * Cylinder and tube: the @p n + 1 positions along the axis of the cell
     * layers from @p first to @p last, graded toward the ends 'Grading' names.
     */
    std::vector<double> axial_positions(const double first, const double last, const unsigned int n) const;

    /**
     * The names of the boundary ids: x0, x1, y0, y1, z0, z1 of a box; hull,
     * x0, x1 of a cylinder; inner, outer, bottom, top, cut0, cut1 of a tube;
     * the physical surface names of a gmsh file ($PhysicalNames, dimension 2).
     */
    std::map<std::string, types::boundary_id> boundary_names() const;
    /** Gmsh only: the physical names of dimension @p dim in the file's header. */
    std::map<std::string, int> gmsh_physical_names(const int dim) const;
    /**
     * Gmsh only: the tag of the selected physical volume, -1 for none; a name
     * that the file does not have is an InputError naming the ones it has.
     */
    int physical_volume_tag(const std::string &body) const;
    static void declare_parameters(ParameterHandler &prm);
    void        parse_parameters(ParameterHandler &prm);
    void        check(const std::string &body) const;
  };

  /** Subsection `Body <name>/Boundary condition <name>`. */
  struct BoundaryConditionParameters
  {
    enum class Type
    {
      fixed,
      displacement,
      traction,
      force,
      pressure,
      normal_displacement
    };
    std::string                    name;
    Type                           type = Type::fixed;
    std::vector<types::boundary_id> boundary_ids;
    /** Names given in 'Boundary ids' (resolved into boundary_ids by the body). */
    std::vector<std::string> boundary_names;
    /** Which displacement components a `displacement` condition prescribes. */
    std::array<bool, 3> components{{true, true, true}};
    /** Three expressions in x, y, z (and t = 0) separated by semicolons. */
    std::string displacement;
    std::string traction;
    /** For `force`: the total force, spread over the faces as a uniform traction. */
    Tensor<1, 3> force;
    /** Scalar pressure expression; positive pressure pushes into the body. */
    std::string pressure;

    static void declare_parameters(ParameterHandler &prm);
    void        parse_parameters(ParameterHandler &prm);
    void        check(const std::string &body) const;

    bool
    is_dirichlet() const
    {
      return type == Type::fixed || type == Type::displacement ||
             type == Type::normal_displacement;
    }
  };

  /** Subsection `Body <name>`. */
  struct BodyParameters
  {
    std::string                              name;
    std::string                              material;
    unsigned int                             fe_degree      = 1;
    unsigned int                             mapping_degree = 0;
    std::string                              body_force;
    MeshParameters                           mesh;
    TransformParameters                      transform;
    std::vector<BoundaryConditionParameters> boundary_conditions;

    static void declare_parameters(ParameterHandler &                prm,
                                   const std::vector<std::string> &bc_names);
    void        parse_parameters(ParameterHandler &prm);
    void        check() const;

    /** The geometry mapping degree actually used (isoparametric if 0). */
    unsigned int
    effective_mapping_degree() const
    {
      return mapping_degree == 0 ? fe_degree : mapping_degree;
    }
  };

  /** Subsection `Verification`: exact answers and acceptance limits. */
  struct VerificationParameters
  {
    /** Exact displacement, three expressions; empty if none is known. */
    std::string  exact_displacement;
    /** `Frame`: empty (scene coordinates) or the body whose mesh frame the
     * exact displacement, probe points and probe references are written in. */
    std::string frame;
    double       max_stress_error = 0;
    double       max_l2_error     = 0;
    double       max_energy_error = 0;
    unsigned int refinement_cycles = 1;
    double       expected_l2_rate = 0, expected_energy_rate = 0;
    double       rate_tolerance = 0.2;
    /** Reference displacement at each probe point (beam theory, literature). */
    std::vector<Tensor<1, 3>> probe_references;
    double                    probe_tolerance = 0.01;
    /** Known frequencies (Hz) of modes 1, 2, ...; 0 marks a rigid-body mode. */
    std::vector<double> reference_frequencies;
    double              frequency_tolerance = 0.005;
    /** Exact volume of the assembly (0: unknown) and the tolerance on it. */
    double exact_volume = 0, volume_tolerance = 1e-6;
    /** Bound on the static solver's iterations (0: none), entry 'Maximum solver iterations'. */
    unsigned int max_solver_iterations = 0;
    /** Compare the matrix-free operator with the assembled matrix (K v). */
    bool compare_matrix_free = false;

    static void declare_parameters(ParameterHandler &prm);
    void        parse_parameters(ParameterHandler &prm);
    void        check() const;
  };

  /** All parameters of a run. */
  struct Parameters
  {
    std::string                     input_file;
    std::vector<MaterialParameters> materials;
    std::vector<BodyParameters>     bodies;
    Tensor<1, 3>                    gravity;
    ContactParameters               contact;
    /** Top-level `Analysis`: static or modal. */
    /** `Analysis`: a static analysis, a modal one, or both (static first). */
    bool                            statics = true;
    bool                            modal = false;
    ModalParameters                 modes;
    SolverParameters                solver;
    OutputParameters                output;
    VerificationParameters          verification;
    /** `Test mode`: no banner, no timings, no graphics, fixed-format output. */
    bool test_mode = false;

    /**
     * Read @p filename (pre-scan for the named lists, declaration, strict
     * parse, checks). Errors are thrown as InputError naming the file.
     * The ParameterHandler is left holding every entry (for printing).
     */
    void read(const std::string &filename, ParameterHandler &prm);

    /** Declare the full parameter set for the given names. */
    static void
    declare_parameters(ParameterHandler &                             prm,
                       const std::vector<std::string> &               materials,
                       const std::vector<std::string> &               bodies,
                       const std::vector<std::vector<std::string>> &bcs);

    /** Boundary names of 'Contact surfaces' into ids (each body's mesh knows its names). */
    void resolve_names();
    /** Cross-object checks (materials exist, boundary ids unique, ...). */
    void check() const;

    const MaterialParameters &material_of(const BodyParameters &body) const;

    /** The Transform of the body named by Verification/Frame (identity if none). */
    const TransformParameters &verification_frame() const;

  private:
    /** Probe points and references from the verification frame to the scene. */
    void map_verification_to_scene();
  };
} // namespace meshtie

#endif
