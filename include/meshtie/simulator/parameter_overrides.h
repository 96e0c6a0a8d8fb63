#ifndef meshtie_simulator_parameter_overrides_h
#define meshtie_simulator_parameter_overrides_h

#include <deal.II/base/parameter_handler.h>

#include <string>
#include <vector>

/**
 * @file The command line's overrides of parameter file entries
 * (`meshtie FILE.prm --set "Body beam/Polynomial degree=4"`): parsed, then
 * applied to a ParameterHandler after its file.
 */
namespace meshtie
{
  using namespace dealii;

  /** One command-line override: the subsections, the entry, the value. */
  struct ParameterOverride
  {
    std::vector<std::string> path;
    std::string              entry, value, text;
  };

  /**
   * `--set "Subsection/Subsection/Entry=value"` (the entry's name and its
   * subsections as in the file, separated by '/'; the value after the first
   * '='), checked: an '=', no empty name, each entry once.
   */
  std::vector<ParameterOverride>
  parse_overrides(const std::vector<std::string> &raw);

  /**
   * The overrides into @p prm, after its file was parsed. A pre-scan
   * (@p complete false) takes those it declares; the full set must declare
   * every one, or the run is refused naming what is there.
   */
  void
  apply_overrides(ParameterHandler                     &prm,
                  const std::vector<ParameterOverride> &overrides,
                  const bool                            complete);
} // namespace meshtie

#endif
