#ifndef meshtie_simulator_parameter_file_h
#define meshtie_simulator_parameter_file_h

#include <string>
#include <vector>

/**
 * @file The parameter file as text, before deal.II's reader parses it:
 * relative paths resolved, the structure checked (what ParameterHandler lets
 * pass silently), includes put in place, and the reader's line numbers told
 * as the user's file and line.
 */
namespace meshtie
{
  /**
   * A relative input path (a mesh file, an include) as the working directory
   * has it, else beside the parameter file @p input_file (a job folder holding
   * its deck and meshes runs from anywhere); unchanged if neither exists (the
   * check that follows names it).
   */
  std::string
  resolve_input_path(const std::string &path, const std::string &input_file);

  /**
   * Refuse what ParameterHandler lets pass silently in @p text (of the file
   * @p filename, following its includes): an entry set twice in the same
   * subsection, a subsection opened twice at the same place, an include cycle,
   * a byte-order mark. Throws InputError.
   */
  void
  check_file_structure(const std::string &filename, const std::string &text);

  /** Where a line of the expanded parameter text came from. */
  struct LineOrigin
  {
    std::string  file;
    unsigned int line;
  };

  /**
   * @p text (of the file @p filename) with every 'include' line replaced by
   * the included file's text, recursively, each path resolved by
   * resolve_input_path() (deal.II's reader looks in the working directory
   * only); @p origin gets every line's file and line.
   */
  std::string
  expand_includes(const std::string       &text,
                  const std::string       &filename,
                  std::vector<LineOrigin> &origin,
                  const unsigned int       depth = 0);

  /** deal.II's "Line <n> of file <name>" of the expanded text told as the
   * user's file and line. */
  std::string
  with_origin(std::string                    message,
              const std::string             &name,
              const std::vector<LineOrigin> &origin);
} // namespace meshtie

#endif
