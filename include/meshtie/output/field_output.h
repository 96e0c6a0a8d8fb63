/**
 * Graphics of the static solution, one file set per body: displacement,
 * nodal-averaged stress tensor and von Mises stress (continuous within a
 * body), body id and MPI rank, and on bodies with slave nodes the contact
 * status (1 tied, -1 untied contact node, 0 elsewhere), the signed gap and the
 * master body of every slave node. VTU/PVTU with high-order cells (curved
 * geometry and smooth fields for p > 1), and optionally XDMF + HDF5.
 */
#ifndef meshtie_output_field_output_h
#define meshtie_output_field_output_h

#include <meshtie/output/output_parameters.h>
#include <meshtie/output/tie_diagnostics.h>
#include <meshtie/system/elastic_system.h>
#include <meshtie/ties/ties.h>

#include <limits>
#include <string>
#include <vector>

namespace meshtie
{
  /**
   * The master files write_static_fields() writes for these arguments (the
   * .vtu or .pvtu of every body, the .xdmf of its HDF5 data), known before
   * they are written (the output folder's manifest lists them first).
   */
  std::vector<std::string>
  static_field_files(const ElasticSystem    &system,
                     const OutputParameters &prm,
                     const unsigned int      cycle,
                     const std::string      &name);

  /**
   * Write the fields of cycle @p cycle; returns the names of the master files
   * written (relative to the output directory). Collective. @p time, if
   * given (a mode's frequency), is written as the files' TIME field data, the
   * cycle as CYCLE. The stress is one symmetric tensor field (9 components),
   * the contact status, gap and master of the slave nodes are constant per
   * cell (no overshoot of interpolated high-order cells). @p error_indicator,
   * if not empty, is one cell vector per body (the estimated error per cell in
   * the energy norm), written as the cell field "error_indicator".
   */
  std::vector<std::string>
  write_static_fields(
    const ElasticSystem                                           &system,
    const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
    const Ties                                                    &ties,
    const InterfaceTraction                                       &traction,
    const OutputParameters                                        &parameters,
    const unsigned int                                             cycle,
    const std::string &name = "static",
    const double       time = std::numeric_limits<double>::lowest(),
    const std::vector<Vector<float>> &error_indicator = {});

  /**
   * The body names as parts of file names: ASCII letters, digits, '.', '-'
   * and '_' kept, any other byte (a space, ':', '/', a non-ASCII letter) made
   * '_'; a name that becomes an earlier body's gets "-<body number>"
   * appended. The graphics of body b are "<analysis>-<name b>...".
   */
  std::vector<std::string>
  body_file_names(const ElasticSystem &system);

  /**
   * The VTU file of body @p body_file_name (see body_file_names()) in step
   * @p cycle of @p analysis ("static", "mode"):
   * "<analysis>-<body>_<cycle>.vtu", one file written by all ranks, when
   * 'Number of grouped files' is 1 or the run has one rank, else the ".pvtu"
   * record of its grouped pieces.
   */
  std::string
  graphics_file_name(const std::string      &analysis,
                     const std::string      &body_file_name,
                     const unsigned int      cycle,
                     const OutputParameters &prm,
                     const MPI_Comm          comm);

  /**
   * A ParaView collection (.pvd) of the whole assembly: one time step per
   * entry of @p steps (its time, then the files of the bodies, one part each),
   * so that every body of an analysis opens in one step (a step's one file
   * may be the .vtm multiblock of its bodies); @p labels are comments
   * before each step.
   */
  std::string
  assembly_pvd(
    const std::vector<std::pair<double, std::vector<std::string>>> &steps,
    const std::vector<std::string> &labels = {});

  /**
   * A VTK multiblock file (.vtm) of one step of the assembly: one block per
   * file of @p files (the bodies'), named by @p block_names (ParaView's block
   * names: the body names as given, not the file-safe ones).
   */
  std::string
  assembly_vtm(const std::vector<std::string> &files,
               const std::vector<std::string> &block_names);

  /**
   * The interface traction at the tied slave nodes as CSV text (rank 0; empty
   * elsewhere and when there are none): position, outward slave normal,
   * traction lambda, sigma n on the slave and the master side, the node's
   * area and its pair. Collective.
   */
  std::string
  interface_traction_csv(const ElasticSystem     &system,
                         const Ties              &ties,
                         const InterfaceTraction &traction);
} // namespace meshtie

#endif
