// Test helper: runs meshtie on a parameter file that must be rejected,
// prints what meshtie printed (standard output, then standard error: under
// mpirun the two streams arrive in no fixed order) and succeeds only if
// meshtie exited with a non-zero status. A first line "# mpirun=N" in the
// parameter file runs meshtie on N ranks.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

int
main(int argc, char **argv)
{
  if (argc != 2)
    {
      std::cerr << "usage: meshtie_expect_failure FILE.prm\n";
      return 2;
    }
  // Open MPI refuses to start as root without these.
  setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 0);
  setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 0);
  std::string   first_line;
  std::ifstream in(argv[1]);
  std::getline(in, first_line);
  std::string command = MESHTIE_EXECUTABLE;
  if (first_line.rfind("# mpirun=", 0) == 0)
    command = std::string(MPIEXEC_EXECUTABLE) + " -n " + first_line.substr(9) +
              " --oversubscribe --quiet " + command;
  char      err_name[] = "/tmp/meshtie_expect_failure_XXXXXX";
  const int err_fd     = mkstemp(err_name);
  if (err_fd < 0)
    return 2;
  close(err_fd);
  command += std::string(" '") + argv[1] + "' 2> " + err_name;
  FILE *pipe = popen(command.c_str(), "r");
  if (pipe == nullptr)
    return 2;
  // Absolute paths differ between machines: print them relative to the
  // folder of the parameter file and to the test sources.
  std::string       prm_dir = argv[1];
  const std::size_t slash   = prm_dir.rfind('/');
  prm_dir =
    slash == std::string::npos ? std::string() : prm_dir.substr(0, slash + 1);
  const std::string prefixes[] = {prm_dir,
                                  std::string(TESTS_SOURCE_DIR) +
                                    "/bad_input/"};
  auto              print      = [&](FILE *from) {
    char buffer[4096];
    while (std::fgets(buffer, sizeof(buffer), from) != nullptr)
      {
        std::string line = buffer;
        for (const auto &prefix : prefixes)
          if (!prefix.empty())
            for (std::size_t pos;
                 (pos = line.find(prefix)) != std::string::npos;)
              line.erase(pos, prefix.size());
        std::cout << line;
      }
  };
  print(pipe);
  const int status = pclose(pipe);
  if (FILE *err = std::fopen(err_name, "r"))
    {
      print(err);
      std::fclose(err);
    }
  std::remove(err_name);
  // the status names the kind of failure (README, "Exit status")
  if (!WIFEXITED(status))
    {
      std::cout
        << "meshtie did not exit (killed by a signal), but should have failed with "
           "its own message\n";
      return 1;
    }
  const int   code    = WEXITSTATUS(status);
  const char *kinds[] = {"success",
                         "input error",
                         "usage",
                         "internal error",
                         "out of memory",
                         "failed computation",
                         "failed verification"};
  if (code == 0)
    {
      std::cout << "meshtie exited with status 0 but should have failed\n";
      return 1;
    }
  std::cout << "meshtie exited with status " << code << " ("
            << (code < 7 ? kinds[code] : "unknown") << "), as expected\n";
  // an internal error is a defect, not the clear message a test expects
  return code == 3 ? 1 : 0;
}
