/**
 * Subsection `Output`: graphics, stresses, probes, the output folder; declared
 * and parsed next to the output code that uses them.
 */
#ifndef meshtie_output_output_parameters_h
#define meshtie_output_output_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/point.h>

#include <limits>
#include <string>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  /** Subsection `Output`. */
  struct OutputParameters
  {
    std::string           directory  = "results";
    bool                  write_vtu  = true;
    bool                  write_hdf5 = false;
    bool                  stress     = true;
    std::vector<Point<3>> probe_points;
    unsigned int          n_groups = 1;

    static void
    declare_parameters(ParameterHandler &prm);
    void
    parse_parameters(ParameterHandler &prm);
  };
} // namespace meshtie

#endif
