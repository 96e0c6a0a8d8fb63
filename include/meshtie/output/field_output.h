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
   * Write the fields of cycle @p cycle; returns the names of the master files
   * written (relative to the output directory). Collective. @p time, if
   * given (a mode's frequency), is written as the files' TIME field data, the
   * cycle as CYCLE. The stress is one symmetric tensor field (9 components),
   * the contact status, gap and master of the slave nodes are cell data (no
   * overshoot of interpolated high-order cells). @p error_indicator, if not
   * empty, is one cell vector per body (the estimated error per cell in the
   * energy norm), written as the cell field "error_indicator".
   */
  std::vector<std::string>
  write_static_fields(const ElasticSystem &                                           system,
                      const std::vector<LinearAlgebra::distributed::Vector<double>> &u,
                      const Ties &                                                    ties,
                      const InterfaceTraction &                                       traction,
                      const OutputParameters &                                        parameters,
                      const unsigned int                                              cycle,
                      const std::string &name = "static",
                      const double       time = std::numeric_limits<double>::lowest(),
                      const std::vector<Vector<float>> &error_indicator = {});

  /**
   * A ParaView collection (.pvd) of the whole assembly: one time step per
   * entry of @p steps (its time, then the files of the bodies, one part each),
   * so that every body of an analysis opens in one step.
   */
  std::string
  assembly_pvd(const std::vector<std::pair<double, std::vector<std::string>>> &steps,
               const std::vector<std::string> &labels = {});

  /**
   * The interface traction at the tied slave nodes as CSV text (rank 0; empty
   * elsewhere and when there are none): position, outward slave normal,
   * traction lambda, sigma n on the slave and the master side, the node's
   * area and its pair. Collective.
   */
  std::string interface_traction_csv(const ElasticSystem &     system,
                                     const Ties &              ties,
                                     const InterfaceTraction & traction);
} // namespace meshtie

#endif
