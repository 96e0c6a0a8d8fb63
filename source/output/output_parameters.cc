#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/output/output_parameters.h>

#include <cmath>

namespace meshtie
{
  // ------------------------------------------------------------ Output
  void
  OutputParameters::declare_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Output");
    prm.declare_entry("Directory",
                      "results",
                      Patterns::Anything(),
                      "Folder for graphics, the summary and copies of the "
                      "input; created if missing.");
    prm.declare_entry("Graphics",
                      "vtu",
                      Patterns::MultipleSelection("none|vtu|hdf5"),
                      "'vtu': one VTU/PVTU set per body with high-order "
                      "cells; 'hdf5': XDMF + HDF5 per body (linear "
                      "sub-cells); 'none': no field output.");
    prm.declare_entry("Stress",
                      "true",
                      Patterns::Bool(),
                      "Recover the stress tensor and von Mises stress "
                      "(averaged at nodes, continuous within each body) for "
                      "the graphics. Costs one pass over the cells.");
    prm.declare_entry("Probe points",
                      "",
                      Patterns::Anything(),
                      "Points where the displacement is printed and stored "
                      "in the summary, separated by semicolons, each three "
                      "comma-separated coordinates, e.g. '10, 0.5, 0.5; 5, "
                      "0.5, 0.5'.");
    prm.declare_entry(
      "Number of grouped files",
      "1",
      Patterns::Integer(0),
      "VTU files written per body and step: 1 (default) means one "
      ".vtu file written by all ranks together (MPI-IO), N > 1 "
      "means N grouped pieces and a .pvtu record, 0 means one "
      "piece per rank and a .pvtu record.");
    prm.leave_subsection();
  }

  void
  OutputParameters::parse_parameters(ParameterHandler &prm)
  {
    prm.enter_subsection("Output");
    directory    = prm.get("Directory");
    const auto g = Utilities::split_string_list(prm.get("Graphics"));
    write_vtu    = std::find(g.begin(), g.end(), "vtu") != g.end();
    write_hdf5   = std::find(g.begin(), g.end(), "hdf5") != g.end();
    stress       = prm.get_bool("Stress");
    n_groups     = prm.get_integer("Number of grouped files");
    probe_points.clear();
    for (const auto &p :
         Utilities::split_string_list(prm.get("Probe points"), ';'))
      {
        const auto c = Utilities::split_string_list(p);
        MESHTIE_REQUIRE(c.size() == 3,
                        "Subsection Output, entry 'Probe points': '" + p +
                          "' has " + std::to_string(c.size()) +
                          " coordinates, expected 3 (points are separated by "
                          "semicolons, coordinates by commas).");
        try
          {
            const auto v = Utilities::string_to_double(c);
            probe_points.emplace_back(v[0], v[1], v[2]);
          }
        catch (...)
          {
            throw InputError("Subsection Output, entry 'Probe points': '" + p +
                             "' is not three numbers.");
          }
      }
    prm.leave_subsection();
  }
} // namespace meshtie
