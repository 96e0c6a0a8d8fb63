/**
 * The run's log: everything written to std::cout and std::cerr on this process
 * is also kept, from the start of main(), and written to a file once the output
 * folder is known (log.txt), then to that file as it is written. Both streams
 * flush after every output operation, so a batch user whose stdout goes to a
 * file or a pipe sees each line when it is printed.
 */
#ifndef meshtie_base_log_h
#define meshtie_base_log_h

#include <string>

namespace meshtie
{
  /** Keep a copy of std::cout and std::cerr (call once, at the start of
   * main()). */
  void
  start_log();

  /**
   * Write what was printed so far to @p path and everything printed from now
   * on. Returns false (and keeps the copy in memory) if the file cannot be
   * opened.
   */
  bool
  log_to_file(const std::string &path);
} // namespace meshtie

#endif
