#include <meshtie/base/exceptions.h>
#include <meshtie/output/output_folder.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

namespace meshtie
{
  namespace
  {
    /**
     * Test hook (unit/output_folder forces two runs into the lock race with
     * it): MESHTIE_TEST_LOCK_PAUSE = "open:S" sleeps S seconds between opening
     * meshtie.lock and locking it, "locked:S" after the lock is taken and
     * written. Unset in every normal run.
     */
    void
    lock_test_pause(const std::string &where)
    {
      const char *v = std::getenv("MESHTIE_TEST_LOCK_PAUSE");
      if (v == nullptr)
        return;
      const std::string s(v);
      const auto        colon = s.find(':');
      if (colon == std::string::npos || s.substr(0, colon) != where)
        return;
      std::this_thread::sleep_for(
        std::chrono::duration<double>(std::atof(s.c_str() + colon + 1)));
    }
  } // namespace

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
      for (const char *fixed : {"summary.json",
                                "summary.json.tmp",
                                "original.prm",
                                "parameters.prm",
                                "log.txt",
                                "static.pvd",
                                "modes.pvd",
                                "target-history.csv"})
        if (name == fixed)
          return true;
      // the graphics of field_output.cc and run_modal.cc
      for (const char *prefix : {"static-", "mode-", "static_", "modes_"})
        if (name.rfind(prefix, 0) == 0)
          for (const char *ext :
               {".vtu", ".pvtu", ".vtm", ".pvd", ".h5", ".xdmf", ".csv"})
            if (name.size() > std::strlen(ext) &&
                name.compare(name.size() - std::strlen(ext),
                             std::strlen(ext),
                             ext) == 0)
              return true;
      return false;
    }

    /** A name a manifest may list: a file of the folder itself. */
    bool
    plain_name(const std::string &name)
    {
      return !name.empty() && name.find('/') == std::string::npos &&
             name != "." && name != ".." &&
             name != OutputFolder::manifest_name && name != "meshtie.lock";
    }

    /** The lines of a manifest (comments and invalid names left out). */
    std::vector<std::string>
    read_manifest(const std::string &file)
    {
      std::vector<std::string> names;
      std::ifstream            in(file);
      std::string              line;
      while (std::getline(in, line))
        if (!line.empty() && line[0] != '#' && plain_name(line))
          names.push_back(line);
      return names;
    }

    /** The pieces a .pvtu record names (Source="..."), relative to its folder.
     */
    std::vector<std::string>
    pvtu_pieces(const std::string &file)
    {
      std::ifstream      in(file);
      std::ostringstream text;
      text << in.rdbuf();
      const std::string        t = text.str();
      std::vector<std::string> pieces;
      for (std::size_t at = t.find("Source=\""); at != std::string::npos;
           at             = t.find("Source=\"", at + 1))
        {
                      const std::size_t begin = at + 8, end = t.find('"', begin);
                      if (end != std::string::npos)
            pieces.push_back(t.substr(begin, end - begin));
        }
      return pieces;
    }

    /**
     * FNV-1a 64 of the input file, then of "\n--set " and each override:
     * identifies the input a summary belongs to (without overrides, the
     * hash of the file alone).
     */
    std::string
    input_hash(const std::string              &file,
               const std::string              &text,
               const std::vector<std::string> &overrides)
    {
      unsigned long long h   = 1469598103934665603ull;
      auto               add = [&h](const char c) {
        h ^= static_cast<unsigned char>(c);
        h *= 1099511628211ull;
      };
      if (!text.empty())
        for (const char c : text)
          add(c);
      else
        {
          std::ifstream in(file, std::ios::binary);
          char          c;
          while (in.get(c))
            add(c);
        }
      for (const auto &o : overrides)
        for (const char x : "\n--set " + o)
          add(x);
      std::ostringstream o;
      o << "fnv1a64:" << std::hex << h;
      return o.str();
    }

    std::string
    now()
    {
      const std::time_t t = std::time(nullptr);
      char              buffer[32];
      std::strftime(buffer,
                    sizeof(buffer),
                    "%Y-%m-%dT%H:%M:%SZ",
                    std::gmtime(&t));
      return buffer;
    }
  } // namespace

  namespace
  {
    const std::string folder_fix =
      " Set 'Directory' in subsection Output to a folder meshtie may create and write.";
  } // namespace

  std::string
  OutputFolder::create_folder() const
  {
    if (directory.empty())
      return "subsection Output: 'Directory' is empty." + folder_fix;
    std::error_code ec;
    if (fs::exists(directory, ec) && !fs::is_directory(directory, ec))
      return "the output folder '" + directory +
             "' exists but is not a folder." + folder_fix;
    if (!fs::create_directories(directory, ec) && ec)
      return "cannot create the output folder '" + directory +
             "': " + ec.message() + "." + folder_fix;
    return "";
  }

  std::string
  OutputFolder::take_lock()
  {
    const std::string &fix = folder_fix;
    std::string        problem;
    // the lock: meshtie.lock held with flock() for the whole run.
    // The kernel releases it when the process ends, however it ends
    // (killed, or a dead rank 0 left as a zombie), so a lock file
    // that no process holds is free whatever it says, and two runs
    // started at the same instant cannot both take it. (Creating
    // the file exclusively and then writing a PID into it left a
    // window in which a second run read the empty file, took it for
    // a dead run's and removed it: 2 of 52 simultaneous pairs both
    // ran into one folder.)
    const std::string lock = directory + "/meshtie.lock";
    for (unsigned int attempt = 0; attempt < 5 && !locked && problem.empty();
         ++attempt)
      {
        const int fd = ::open(lock.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
        if (fd < 0)
          {
            problem = "cannot write into the output folder '" + directory +
                      "': " + std::strerror(errno) + "." + fix;
            break;
          }
        lock_test_pause("open");
        if (::flock(fd, LOCK_EX | LOCK_NB) != 0)
          {
            const int err = errno;
            if (err != EWOULDBLOCK)
              {
                ::close(fd);
                problem = "cannot lock '" + lock + "' (" + std::strerror(err) +
                          "): the output folder must be on a file system that "
                          "supports file locks (flock)." +
                          fix;
                break;
              }
            long        pid = 0;
            std::string holder, started;
            {
              std::ifstream in(lock);
              in >> pid >> holder >> started;
            }
            ::close(fd);
            problem = "another meshtie run holds the output folder '" +
                      directory + "'" +
                      (pid > 0 ? " (process " + std::to_string(pid) + " on " +
                                   holder + ", started " + started + ")" :
                                 std::string()) +
                      ". Wait for it, or give this run another 'Directory' in "
                      "subsection Output.";
            break;
          }
        // the file may have been removed by the run that held it
        // between this run's open and its lock: then it is no lock
        struct stat held, named;
        if (::fstat(fd, &held) != 0 || ::stat(lock.c_str(), &named) != 0 ||
            held.st_ino != named.st_ino || held.st_dev != named.st_dev)
          {
            ::close(fd);
            continue;
          }
        char host[256] = "";
        gethostname(host, sizeof(host) - 1);
        const std::string text =
          std::to_string(getpid()) + " " + host + " " + now() + "\n";
        const bool ok = ::ftruncate(fd, 0) == 0 &&
                        ::pwrite(fd, text.data(), text.size(), 0) ==
                          static_cast<ssize_t>(text.size());
        if (!ok)
          {
            ::close(fd);
            problem = "cannot write '" + lock + "' (disk full?)." + fix;
            break;
          }
        lock_fd = fd;
        locked  = true;
        lock_test_pause("locked");
      }
    if (!locked && problem.empty())
      problem = "cannot take the lock '" + lock +
                "' of the output folder (it was "
                "replaced 5 times while this run took it)." +
                fix;
    return problem;
  }

  std::string
  OutputFolder::check_input_outside(
    const std::vector<std::string> &previous) const
  {
    // the input itself in the folder under a name this run writes, or one
    // the previous run wrote, would be overwritten or removed
    std::error_code   ec;
    const fs::path    in   = fs::weakly_canonical(input_file, ec);
    const fs::path    dir  = fs::weakly_canonical(directory, ec);
    const std::string name = in.filename().string();
    if (!ec && in.parent_path() == dir &&
        (written_by_meshtie(name) || name == "log.txt" ||
         name == manifest_name || name == "meshtie.lock" ||
         std::find(previous.begin(), previous.end(), name) != previous.end()))
      return "the input file '" + input_file + "' lies in the output folder '" +
             directory +
             "' under the name of a file meshtie writes or removes "
             "there ('" +
             name +
             "'): the run would destroy its own input. Copy the "
             "input to another name or folder (for example '" +
             (dir / ("deck-" + name)).string() +
             "'), or set another 'Directory' "
             "in subsection Output.";
    return "";
  }

  void
  OutputFolder::remove_previous_run(const std::vector<std::string> &previous,
                                    const bool has_manifest)
  {
    std::error_code ec;
    // exactly the files the previous run wrote; its summary stays
    // until this run's is complete (renamed over it)
    unsigned int n = 0, kept = 0;
    for (const auto &name : previous)
      {
        const fs::path f = fs::path(directory) / name;
        if (name == "summary.json")
          {
            kept += fs::exists(f, ec) ? 1 : 0;
            continue;
          }
        if (fs::is_regular_file(f, ec) && fs::remove(f, ec))
          ++n;
      }
    if (n > 0 || kept > 0)
      note =
        "Output folder " + directory + ": removed the " + std::to_string(n) +
        " files of the previous run (" + manifest_name + ")" +
        (kept > 0 ? ", its summary.json stays until this run's is complete" :
                    "");
    else if (!has_manifest)
      {
        // a folder of a meshtie before the manifest, or a user's:
        // nothing is removed on a guess
        unsigned int looks = 0;
        for (const auto &entry : fs::directory_iterator(directory))
          if (entry.is_regular_file() &&
              written_by_meshtie(entry.path().filename().string()))
            ++looks;
        if (looks > 0)
          note =
            "Output folder " + directory + ": " + std::to_string(looks) +
            " files look like an earlier run's but no " + manifest_name +
            " says so; they are left in place (files of this run's names are "
            "overwritten; remove the others by hand if they are stale)";
      }
  }

  std::string
  OutputFolder::start_manifest(const std::string &manifest)
  {
    // this run's manifest: summary.json first (if this run is
    // killed, the next removes the summary it left)
    std::ofstream out(manifest);
    out << "# meshtie " << MESHTIE_VERSION
        << ": the files written by the run of '" << input_file << "' started "
        << now() << ". The next run into this folder removes exactly these.\n"
        << "summary.json\n";
    out.close();
    recorded.insert("summary.json");
    if (!out)
      return "cannot write '" + manifest + "' (disk full?).";
    return "";
  }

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
          problem = create_folder();
          if (problem.empty())
            problem = take_lock();
          std::error_code ec;
          const fs::path  manifest = fs::path(directory) / manifest_name;
          const bool has_manifest = problem.empty() && fs::exists(manifest, ec);
          const std::vector<std::string> previous =
            has_manifest ? read_manifest(manifest.string()) :
                           std::vector<std::string>();
          if (problem.empty())
            problem = check_input_outside(previous);
          if (problem.empty())
            {
              remove_previous_run(previous, has_manifest);
              problem = start_manifest(manifest.string());
            }
          if (!problem.empty() && locked)
            release_lock();
        }
      catch (const std::exception &e)
        {
          problem =
            "cannot prepare the output folder '" + directory +
            "': " + e.what() +
            ". Set 'Directory' in subsection Output to a writable folder.";
        }
    locked = Utilities::MPI::broadcast(comm, locked, 0);
    note   = Utilities::MPI::broadcast(comm, note, 0);
    share(problem, comm);
  }

  void
  OutputFolder::release_lock()
  {
    // removed while still held, then let go: a run that opened the old file
    // meanwhile finds it gone once it holds it, and takes a new one
    if (lock_fd >= 0)
      {
        std::error_code ec;
        fs::remove(directory + "/meshtie.lock", ec);
        ::close(lock_fd);
        lock_fd = -1;
      }
    locked = false;
  }

  OutputFolder::~OutputFolder()
  {
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      release_lock();
  }

  void
  OutputFolder::record(const std::string &name) const
  {
    std::string problem;
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      {
        std::vector<std::string> names{name};
        if (name.size() > 5 && name.compare(name.size() - 5, 5, ".pvtu") == 0)
          for (const auto &piece : pvtu_pieces(directory + "/" + name))
            names.push_back(piece);
        if (name.size() > 5 && name.compare(name.size() - 5, 5, ".xdmf") == 0)
          names.push_back(name.substr(0, name.size() - 5) + ".h5");
        std::ofstream out(directory + "/" + manifest_name, std::ios::app);
        for (const auto &n : names)
          if (plain_name(n) && recorded.insert(n).second)
            out << n << '\n';
        out.close();
        if (!out)
          problem = "cannot write '" + directory + "/" + manifest_name +
                    "' (disk full?).";
      }
    share(problem, comm);
  }

  void
  OutputFolder::write(const std::string &name, const std::string &text) const
  {
    record(name);
    std::string problem;
    if (Utilities::MPI::this_mpi_process(comm) == 0)
      {
        const std::string file = directory + "/" + name;
        std::ofstream     out(file);
        out << text;
        out.close();
        if (!out)
          problem =
            "cannot write '" + file + "' (folder not writable, or disk full?).";
      }
    share(problem, comm);
  }

  void
  OutputFolder::write_summary(Json summary) const
  {
    summary["complete"]    = true;
    summary["finished_at"] = now();
    summary["input"]       = input_file;
    summary["input_hash"]  = input_hash(input_file, input_text, overrides);
    if (!overrides.empty())
      {
        Json o = Json::array();
        for (const auto &x : overrides)
          o.push_back(x);
        summary["overrides"] = o;
      }
    record("summary.json.tmp");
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
            problem = "cannot write '" + file +
                      ".tmp' (folder not writable, or disk full?).";
        }
        std::error_code ec;
        if (problem.empty())
          fs::rename(file + ".tmp", file, ec);
        if (problem.empty() && ec)
          problem = "cannot rename '" + file + ".tmp' to '" + file +
                    "': " + ec.message() + ".";
      }
    share(problem, comm);
  }
} // namespace meshtie
