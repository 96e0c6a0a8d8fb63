#include <meshtie/base/exceptions.h>
#include <meshtie/output/output_folder.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

namespace meshtie
{
  namespace
  {
    namespace fs = std::filesystem;

    /** Throw on every rank if rank 0 found a problem. */
    void
    share(const std::string &problem, const MPI_Comm comm)
    {
      const std::string p = Utilities::MPI::broadcast(comm, problem, 0);
      if (!p.empty())
        throw InputError(p);
    }

    /** Files meshtie writes into its output folder. */
    bool
    written_by_meshtie(const std::string &name)
    {
      for (const char *fixed : {"summary.json", "summary.json.tmp", "original.prm", "parameters.prm"})
        if (name == fixed)
          return true;
      // the graphics of field_output.cc and run_modal.cc
      for (const char *prefix : {"static-", "mode-"})
        if (name.rfind(prefix, 0) == 0)
          for (const char *ext : {".vtu", ".pvtu", ".pvd", ".h5", ".xdmf", ".csv"})
            if (name.size() > std::strlen(ext) &&
                name.compare(name.size() - std::strlen(ext), std::strlen(ext), ext) == 0)
              return true;
      return false;
    }

    /** FNV-1a 64 of the input file: identifies the input a summary belongs to. */
    std::string
    input_hash(const std::string &file)
    {
      std::ifstream      in(file, std::ios::binary);
      unsigned long long h = 1469598103934665603ull;
      char               c;
      while (in.get(c))
        {
          h ^= static_cast<unsigned char>(c);
          h *= 1099511628211ull;
        }
      std::ostringstream o;
      o << "fnv1a64:" << std::hex << h;
      return o.str();
    }

    std::string
    now()
    {
      const std::time_t t = std::time(nullptr);
      char              buffer[32];
      std::strftime(buffer, sizeof(buffer), "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
      return buffer;
    }
  } // namespace

  OutputFolder::OutputFolder(const std::string &directory_,
                             const std::string &input_file_,
                             const MPI_Comm     comm_)
    : directory(directory_)
    , input_file(input_file_)
    , comm(comm_)
  {
    std::string problem;
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      try
        {
          const std::string fix = " Set 'Directory' in subsection Output to a folder meshtie may create and write.";
          if (directory.empty())
            problem = "subsection Output: 'Directory' is empty." + fix;
          else
            {
              std::error_code ec;
              if (fs::exists(directory, ec) && !fs::is_directory(directory, ec))
                problem = "the output folder '" + directory + "' exists but is not a folder." + fix;
              else if (!fs::create_directories(directory, ec) && ec)
                problem = "cannot create the output folder '" + directory + "': " + ec.message() + "." + fix;
            }
          if (problem.empty())
            {
              // the lock: created exclusively; one left by a dead process is taken over
              const std::string lock = directory + "/meshtie.lock";
              for (unsigned int attempt = 0; attempt < 2 && !locked && problem.empty(); ++attempt)
                {
                  const int fd = ::open(lock.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
                  if (fd >= 0)
                    {
                      char host[256] = "";
                      gethostname(host, sizeof(host) - 1);
                      const std::string text = std::to_string(getpid()) + " " + host + " " + now() + "\n";
                      const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
                      ::close(fd);
                      if (!ok)
                        problem = "cannot write '" + lock + "' (disk full?)." + fix;
                      locked = ok;
                      break;
                    }
                  if (errno != EEXIST)
                    {
                      problem = "cannot write into the output folder '" + directory + "': " +
                                std::strerror(errno) + "." + fix;
                      break;
                    }
                  long        pid = 0;
                  std::string holder, started;
                  {
                    std::ifstream in(lock);
                    in >> pid >> holder >> started;
                  }
                  char host[256] = "";
                  gethostname(host, sizeof(host) - 1);
                  const bool alive = pid > 0 && (holder != host || ::kill(pid, 0) == 0 || errno == EPERM);
                  if (alive)
                    problem = "another meshtie run holds the output folder '" + directory +
                              "' (process " + std::to_string(pid) + " on " + holder + ", started " +
                              started + "). Wait for it, give this run another 'Directory', or "
                              "remove '" + lock + "' if that run is gone.";
                  else
                    {
                      std::error_code rm;
                      fs::remove(lock, rm); // a run that died: take the folder over
                    }
                }
            }
          if (problem.empty())
            {
              // files of an earlier run would be mistaken for this one's
              unsigned int n = 0;
              for (const auto &entry : fs::directory_iterator(directory))
                if (entry.is_regular_file() && written_by_meshtie(entry.path().filename().string()))
                  {
                    fs::remove(entry.path());
                    ++n;
                  }
              if (n > 0)
                note = "Output folder " + directory + ": removed " + std::to_string(n) +
                       " files of an earlier run";
            }
        }
      catch (const std::exception &e)
        {
          problem = "cannot prepare the output folder '" + directory + "': " + e.what() +
                    ". Set 'Directory' in subsection Output to a writable folder.";
        }
    locked = Utilities::MPI::broadcast(comm, locked, 0);
    note   = Utilities::MPI::broadcast(comm, note, 0);
    share(problem, comm);
  }

  OutputFolder::~OutputFolder()
  {
    if (locked && Utilities::MPI::this_mpi_process(comm) == 0)
      {
        std::error_code ec;
        fs::remove(directory + "/meshtie.lock", ec);
      }
  }

  void
  OutputFolder::write(const std::string &name, const std::string &text) const
  {
    std::string problem;
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      {
        const std::string file = directory + "/" + name;
        std::ofstream     out(file);
        out << text;
        out.close();
        if (!out)
          problem = "cannot write '" + file + "' (folder not writable, or disk full?).";
      }
    share(problem, comm);
  }

  void
  OutputFolder::write_summary(Json summary) const
  {
    summary["complete"]    = true;
    summary["finished_at"] = now();
    summary["input"]       = input_file;
    summary["input_hash"]  = input_hash(input_file);
    std::string problem;
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      {
        const std::string file = directory + "/summary.json";
        {
          std::ofstream out(file + ".tmp");
          summary.write(out);
          out << '\n';
          out.close();
          if (!out)
            problem = "cannot write '" + file + ".tmp' (folder not writable, or disk full?).";
        }
        std::error_code ec;
        if (problem.empty())
          fs::rename(file + ".tmp", file, ec);
        if (problem.empty() && ec)
          problem = "cannot rename '" + file + ".tmp' to '" + file + "': " + ec.message() + ".";
      }
    share(problem, comm);
  }
} // namespace meshtie
