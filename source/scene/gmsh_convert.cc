/**
 * Binary gmsh files and other format versions, converted by the gmsh library
 * (see gmsh_convert.h).
 */
#include <meshtie/base/exceptions.h>
#include <meshtie/scene/gmsh_convert.h>

#include <fcntl.h>
#include <gmsh.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

namespace meshtie
{
  namespace
  {
    /**
     * The library's conversion of @p file_name into @p copy; an empty string,
     * or the library's message.
     */
    std::string
    convert(const std::string &file_name, const std::string &copy)
    {
      std::string failure;
      bool        initialized = false;
      try
        {
          // without the user's gmsh configuration files
          gmsh::initialize(0, nullptr, false);
          initialized = true;
          // quiet, and the first error thrown as an exception
          // (General.AbortOnError = 3) before the reader goes on with
          // corrupt data; the last error's text is the message
          gmsh::option::setNumber("General.Terminal", 0);
          gmsh::option::setNumber("General.Verbosity", 0);
          gmsh::option::setNumber("General.AbortOnError", 3);
          gmsh::open(file_name);
          // everything the file holds (no element dropped for lack of a
          // physical group: the reader decides), as ASCII 4.1, without
          // parametric coordinates
          gmsh::option::setNumber("Mesh.Binary", 0);
          gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
          gmsh::option::setNumber("Mesh.SaveAll", 1);
          gmsh::option::setNumber("Mesh.SaveParametric", 0);
          gmsh::write(copy);
        }
      catch (const std::exception &e)
        {
          failure = e.what();
        }
      catch (const std::string &e)
        {
          failure = e;
        }
      catch (...)
        {
          failure = "(no message)";
        }
      if (!failure.empty() && initialized)
        try
          {
            std::string last;
            gmsh::logger::getLastError(last);
            if (!last.empty())
              failure = last;
          }
        catch (...)
          {}
      if (initialized)
        try
          {
            gmsh::finalize();
          }
        catch (...)
          {}
      return failure.empty() && !std::ifstream(copy).good() ?
               "no file written" :
               failure;
    }
  } // namespace

  std::string
  gmsh_ascii_text(const std::string &file_name, const std::string &what)
  {
    // a temporary file of this process (gmsh writes files, not strings)
    static unsigned int counter = 0;
    const char         *tmp     = std::getenv("TMPDIR");
    const std::string   copy =
      std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") +
      "/meshtie-gmsh-" + std::to_string(::getpid()) + "-" +
      std::to_string(counter++) + ".msh";
    // in a child process: the library's readers are not made for broken
    // files (a crash or a hang there ends the child, not the run), and the
    // child calls no MPI function
    std::string failure;
    int         pipe_ends[2];
    MESHTIE_REQUIRE(::pipe(pipe_ends) == 0,
                    what + ": cannot start reading the gmsh file '" +
                      file_name + "' through the gmsh library (no pipe: " +
                      std::strerror(errno) + ").");
    std::fflush(nullptr);
    const pid_t child = ::fork();
    if (child == 0)
      {
        // a crash in the library ends the child at once and prints nothing
        // (the MPI library's handlers, inherited, hung in it under mpirun,
        // and each rank's child printed glibc's words): the parent says
        // what happened, once
        for (const int s : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT})
          ::signal(s, SIG_DFL);
        ::setenv("LIBC_FATAL_STDERR_", "1", 1);
        const int null = ::open("/dev/null", O_WRONLY);
        if (null >= 0)
          {
            ::dup2(null, STDOUT_FILENO);
            ::dup2(null, STDERR_FILENO);
            ::close(null);
          }
        ::close(pipe_ends[0]);
        const std::string message = convert(file_name, copy);
        std::size_t       written = 0;
        while (written < message.size())
          {
            const ssize_t n = ::write(pipe_ends[1],
                                      message.data() + written,
                                      message.size() - written);
            if (n <= 0)
              break;
            written += n;
          }
        ::close(pipe_ends[1]);
        ::_exit(message.empty() ? 0 : 1);
      }
    ::close(pipe_ends[1]);
    if (child < 0)
      {
        ::close(pipe_ends[0]);
        throw InputError(what + ": cannot start reading the gmsh file '" +
                         file_name +
                         "' through the gmsh library (no child process: " +
                         std::strerror(errno) + ").");
      }
    // the child's message, then its end; at most 10 minutes
    const auto start = std::chrono::steady_clock::now();
    char       buffer[4096];
    for (;;)
      {
        pollfd        p{pipe_ends[0], POLLIN, 0};
        const int     ready = ::poll(&p, 1, 1000);
        const ssize_t n =
          ready > 0 ? ::read(pipe_ends[0], buffer, sizeof(buffer)) : -1;
        if (n > 0)
          failure.append(buffer, n);
        else if (ready > 0 || (ready < 0 && errno != EINTR))
          break; // end of the child's message
        if (std::chrono::steady_clock::now() - start > std::chrono::minutes(10))
          {
            ::kill(child, SIGKILL);
            failure = "it did not finish within 10 minutes";
            break;
          }
      }
    ::close(pipe_ends[0]);
    int status = 0;
    while (::waitpid(child, &status, 0) < 0 && errno == EINTR)
      {}
    if (failure.empty() && WIFSIGNALED(status))
      {
        // which crash signal a corrupt heap ends in depends on the memory
        // allocator: the crash signals are named alike
        const int  signal_number = WTERMSIG(status);
        const bool crash         = signal_number == SIGSEGV ||
                           signal_number == SIGBUS || signal_number == SIGFPE ||
                           signal_number == SIGILL || signal_number == SIGABRT;
        failure = crash ? std::string("the library crashed while reading it "
                                      "(a file it cannot parse)") :
                          "the library's reader was stopped by signal " +
                            std::to_string(signal_number);
      }
    else if (failure.empty() &&
             (!WIFEXITED(status) || WEXITSTATUS(status) != 0))
      failure = "(no message)";

    std::string text;
    if (failure.empty())
      {
        std::ifstream      in(copy, std::ios::binary);
        std::ostringstream s;
        s << in.rdbuf();
        text = s.str();
      }
    std::remove(copy.c_str());
    if (!failure.empty())
      throw InputError(
        what +
        ": the gmsh library (which meshtie asks to read binary files "
        "and format versions other than 2.2 and 4.1) cannot read '" +
        file_name + "': " + failure +
        ". Check that gmsh itself opens it ('gmsh " + file_name +
        "'), and save "
        "it again as ASCII format 4.1 ('Mesh.MshFileVersion = 4.1; "
        "Mesh.Binary = 0;').");
    return text;
  }
} // namespace meshtie
