/**
 * The output folder of a run (Output/Directory). A run owns it: a lock file
 * keeps a second run out while this one is alive (a lock left by a run that
 * died is taken over). A run owns only the files it wrote: each is recorded,
 * as it is written, in the folder's manifest meshtie-files.txt, and the next
 * run removes exactly the files of that list and nothing else (a user's own
 * files stay, whatever their names). summary.json is written last and
 * atomically (a temporary file renamed), with the time, a hash of the input
 * and "complete": true; the previous run's summary stays until then, so a
 * killed run leaves it in place. An input file inside the folder under a name
 * meshtie writes there is refused before anything is written. Every write is
 * checked; a failure is an InputError naming the file. Collective: rank 0
 * does the file work, every rank learns the outcome.
 */
#ifndef meshtie_output_output_folder_h
#define meshtie_output_output_folder_h

#include <deal.II/base/mpi.h>

#include <meshtie/base/json.h>

#include <set>
#include <string>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  class OutputFolder
  {
  public:
    OutputFolder(const std::string &directory,
                 const std::string &input_file,
                 const MPI_Comm     comm);
    /** Releases the lock. */
    ~OutputFolder();

    /** One line for the log: what the folder held from an earlier run (empty if
     * nothing). */
    const std::string &
    cleanup_note() const
    {
      return note;
    }

    /** The name of the manifest in the folder. */
    static constexpr const char *manifest_name = "meshtie-files.txt";

    /**
     * Record the file @p name (relative to the folder) in the manifest: this
     * run wrote it, the next run removes it. A ".pvtu" record brings its
     * pieces (the files it names) along, an ".xdmf" file its ".h5" data.
     * Collective.
     */
    void
    record(const std::string &name) const;

    /** Write @p text to the file @p name in the folder, checked and recorded
     * (rank 0). Collective. */
    void
    write(const std::string &name, const std::string &text) const;

    /**
     * Write summary.json atomically with "complete", the time and the input
     * hash (of the file, and of the command line's overrides, if any).
     * Collective.
     */
    void
    write_summary(Json summary) const;

    /** The command line's overrides ('--set'), which the summary lists and the
     * hash covers. */
    std::vector<std::string> overrides;
    /** The input's text as the run read it (the hash's; the file is read again
     * if empty). */
    std::string input_text;

  private:
    std::string directory, input_file, note;
    MPI_Comm    comm;
    bool        locked = false;
    /** Rank 0: the open meshtie.lock this run holds with flock() (-1: none). */
    int lock_fd = -1;
    /** Remove meshtie.lock and let it go (rank 0). */
    void
    release_lock();
    // the constructor's steps on rank 0, each returning the problem that
    // stops the run (empty: none)
    /** The folder created, or why it cannot be. */
    std::string
    create_folder() const;
    /** meshtie.lock taken with flock() and filled with PID, host and start. */
    std::string
    take_lock();
    /** The input is not in the folder under a name meshtie writes or removes
     * (@p previous: the names the previous run's manifest lists). */
    std::string
    check_input_outside(const std::vector<std::string> &previous) const;
    /** Exactly the previous run's files removed (its summary.json kept until
     * this run's is complete); the note says what was done. */
    void
    remove_previous_run(const std::vector<std::string> &previous,
                        bool                            has_manifest);
    /** This run's manifest @p manifest, summary.json first. */
    std::string
    start_manifest(const std::string &manifest);
    /** The names recorded so far (rank 0). */
    mutable std::set<std::string> recorded;
  };
} // namespace meshtie

#endif
