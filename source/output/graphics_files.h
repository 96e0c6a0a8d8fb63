/**
 * How the graphics files are named and written (private to output/): every
 * write checked where it happens, with the file named and its cause.
 */
#ifndef meshtie_output_graphics_files_h
#define meshtie_output_graphics_files_h

#include <deal.II/base/exceptions.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/utilities.h>

#include <meshtie/base/exceptions.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

namespace meshtie
{
  using namespace dealii;

  /**
   * A graphics file written by @p write (collective): rank 0 first opens
   * @p path for appending, so that a folder in the way, a read-only file or
   * a full disk is named with its cause before deal.II tries; an error
   * deal.II raises while writing (the disk filling up) is given in
   * meshtie's words with the file, on every rank.
   */
  template <typename Write>
  inline void
  checked_write(const std::string &path,
                const MPI_Comm     comm,
                const Write       &write)
  {
    std::string problem;
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      {
        errno = 0;
        std::ofstream probe(path, std::ios::app);
        if (!probe)
          problem =
            "cannot write the graphics file '" + path +
            "': " + std::strerror(errno != 0 ? errno : EIO) +
            ". Check that the output folder is writable, that the disk has room, "
            "and that no folder or read-only file of that name is in the way.";
      }
    problem = Utilities::MPI::broadcast(comm, problem, 0);
    if (!problem.empty())
      throw InputError(problem);
    try
      {
        write();
      }
    catch (const ExceptionBase &e)
      {
        std::ostringstream o;
        e.print_info(o);
        std::string info = Utilities::trim(o.str());
        info             = info.substr(0, info.find('\n'));
        problem =
          "cannot write the graphics file '" + path + "' (" + info +
          "). Check that the disk has room and the output folder is writable.";
      }
    // the first rank's reason, on every rank
    const auto reasons = Utilities::MPI::all_gather(comm, problem);
    for (const auto &r : reasons)
      if (!r.empty())
        throw InputError(r);
  }

  /** "<analysis>-<body>-<cycle>": the HDF5 data and XDMF file of a body's
   * step. */
  inline std::string
  hdf5_stem(const std::string &analysis,
            const std::string &body_file_name,
            const unsigned int cycle)
  {
    return analysis + "-" + body_file_name + "-" +
           Utilities::int_to_string(cycle, 2);
  }
} // namespace meshtie

#endif
