/**
 * The output folder of a run (Output/Directory). A run owns it: a lock file
 * keeps a second run out while this one is alive (a lock left by a run that
 * died is taken over), the files an earlier meshtie run left there are removed
 * first (one line says how many), and summary.json is written last and
 * atomically (a temporary file renamed), with the time, a hash of the input
 * and "complete": true, so a summary beside the other files always belongs to
 * them. Every write is checked; a failure is an InputError naming the file.
 * Collective: rank 0 does the file work, every rank learns the outcome.
 */
#ifndef meshtie_output_output_folder_h
#define meshtie_output_output_folder_h

#include <deal.II/base/mpi.h>

#include <meshtie/base/json.h>

#include <string>

namespace meshtie
{
  using namespace dealii;

  class OutputFolder
  {
  public:
    OutputFolder(const std::string &directory, const std::string &input_file, const MPI_Comm comm);
    /** Releases the lock. */
    ~OutputFolder();

    /** One line for the log: what the folder held from an earlier run (empty if nothing). */
    const std::string &cleanup_note() const { return note; }

    /** Write @p text to the file @p name in the folder, checked (rank 0). Collective. */
    void write(const std::string &name, const std::string &text) const;

    /** Write summary.json atomically with "complete", the time and the input hash. Collective. */
    void write_summary(Json summary) const;

  private:
    std::string directory, input_file, note;
    MPI_Comm    comm;
    bool        locked = false;
  };
} // namespace meshtie

#endif
