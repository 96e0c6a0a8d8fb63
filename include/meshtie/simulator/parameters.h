/**
 * The scene and run parameters of meshtie, read from one ParameterHandler
 * file. Bodies, materials and the boundary conditions of each body are
 * named lists (`set Bodies = frame, panel` then `subsection Body frame`),
 * declared after a cheap pre-scan of the file. Every subsection's struct
 * declares, parses and checks its own entries, next to the code that uses
 * them (material_parameters.h, mesh_parameters.h, body_parameters.h,
 * output/verification_parameters.h, output_parameters.h,
 * solver_parameters.h, contact_parameters.h); Parameters reads the file and
 * holds the checks that involve several of them.
 */
#ifndef meshtie_simulator_parameters_h
#define meshtie_simulator_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>
#include <deal.II/base/types.h>

#include <meshtie/base/expressions.h>
#include <meshtie/output/error_estimate_parameters.h>
#include <meshtie/output/output_parameters.h>
#include <meshtie/output/verification_parameters.h>
#include <meshtie/scene/body_parameters.h>
#include <meshtie/scene/material_parameters.h>
#include <meshtie/scene/point_location.h>
#include <meshtie/scene/transform.h>
#include <meshtie/simulator/target_parameters.h>
#include <meshtie/solvers/solver_parameters.h>
#include <meshtie/ties/contact_parameters.h>

#include <array>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  struct LineOrigin;
  struct ParameterOverride;

  /** All parameters of a run. */
  struct Parameters
  {
    std::string                     input_file;
    std::vector<MaterialParameters> materials;
    std::vector<BodyParameters>     bodies;
    Tensor<1, 3>                    gravity;
    /** `Point forces` of subsection Loads (scene coordinates). */
    std::vector<PointForce> point_forces;
    ContactParameters       contact;
    /** `Analysis`: a static analysis, a modal one, or both (static first). */
    bool                     statics = true;
    bool                     modal   = false;
    ModalParameters          modes;
    SolverParameters         solver;
    OutputParameters         output;
    VerificationParameters   verification;
    ErrorEstimateParameters  error_estimate;
    TargetAccuracyParameters target;
    /** `Test mode`: no banner, no timings, no graphics, fixed-format output. */
    bool test_mode = false;
    /**
     * `meshtie --dry-run FILE`: the meshes, DoFs, ties and supports built and
     * checked, the work and memory per rank and the solver reported, nothing
     * assembled or solved (not a parameter of the file).
     */
    bool dry_run = false;

    /**
     * Read @p filename (pre-scan for the named lists, declaration, strict
     * parse, checks). Errors are thrown as InputError naming the file.
     * The ParameterHandler is left holding every entry (for printing).
     */
    void
    read(const std::string              &filename,
         ParameterHandler               &prm,
         const std::vector<std::string> &overrides = {},
         const std::string              *text      = nullptr);

    /**
     * The parameter file's text as read (once: every pass parses it, the
     * output folder copies it to original.prm and hashes it). With @p text
     * given to read(), that text (standard input), named @p filename.
     */
    std::string input_text;

    /**
     * The command line's overrides (`--set "Body beam/Polynomial degree=4"`),
     * as applied after the file: "Body beam/Polynomial degree = 4".
     */
    std::vector<std::string> overrides;

    /**
     * `Input deck` (or `meshtie deck.inp`): a CalculiX/Abaqus deck read first,
     * its translation (scene/abaqus_deck.h) parsed before the file's own
     * entries, which override it. The output folder keeps the translation
     * (deck.prm, deck.msh): `meshtie <folder>/deck.prm` runs the same scene.
     */
    std::string              deck_file;
    std::string              deck_parameters, deck_mesh;
    std::vector<std::string> deck_notes;

    /** Declare the full parameter set for the given names. */
    static void
    declare_parameters(ParameterHandler                            &prm,
                       const std::vector<std::string>              &materials,
                       const std::vector<std::string>              &bodies,
                       const std::vector<std::vector<std::string>> &bcs);

    /** Boundary names of 'Contact surfaces' into ids (each body's mesh knows
     * its names). */
    void
    resolve_names();
    /** The supports of the scene (conditions with reactions), as
     * "body/condition". */
    std::vector<std::string>
    support_names() const;
    /** Cross-object checks (materials exist, boundary ids unique, ...). */
    void
    check() const;

    const MaterialParameters &
    material_of(const BodyParameters &body) const;

    /** The Transform of the body named by Verification/Frame (identity if
     * none). */
    const TransformParameters &
    verification_frame() const;

  private:
    /** 'Input deck': the CalculiX/Abaqus deck translated, its parameters put
     * before @p parse_text (and their origin before @p origin). */
    void
    translate_deck(const std::string                    &filename,
                   const std::vector<ParameterOverride> &overrides,
                   std::string                          &parse_text,
                   std::vector<LineOrigin>              &origin);
    /** Every subsection's struct parsed from @p prm (the file's values). */
    void
    parse_sections(ParameterHandler               &prm,
                   const std::vector<std::string> &material_names,
                   const std::vector<std::string> &body_names,
                   const std::vector<std::string> &file_bodies,
                   const std::string              &filename);
    /** Probe points and references from the verification frame to the scene. */
    void
    map_verification_to_scene();
    // the parts of check(), in its order (parameters_check.cc)
    void
    check_bodies() const;
    void
    check_verification() const;
    void
    check_error_estimate() const;
    void
    check_contact_names() const;
    void
    check_loads() const;
    void
    check_solver() const;
    void
    check_mixed_formulation() const;
    void
    check_modal_entries() const;
    void
    check_names_and_references() const;
  };
} // namespace meshtie

#endif
