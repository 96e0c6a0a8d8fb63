// Test helper: runs meshtie on a parameter file that must be rejected,
// prints what meshtie printed (standard output and error) and succeeds only
// if meshtie exited with a non-zero status. A first line "# mpirun=N" in the
// parameter file runs meshtie on N ranks.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include <sys/wait.h>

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
  command += std::string(" '") + argv[1] + "' 2>&1";
  FILE *pipe = popen(command.c_str(), "r");
  if (pipe == nullptr)
    return 2;
  // Absolute paths differ between machines: print them relative to the
  // folder of the parameter file and to the test sources.
  std::string       prm_dir = argv[1];
  const std::size_t slash   = prm_dir.rfind('/');
  prm_dir = slash == std::string::npos ? std::string() : prm_dir.substr(0, slash + 1);
  const std::string prefixes[] = {prm_dir, std::string(TESTS_SOURCE_DIR) + "/bad_input/"};
  char buffer[4096];
  while (std::fgets(buffer, sizeof(buffer), pipe) != nullptr)
    {
      std::string line = buffer;
      for (const auto &prefix : prefixes)
        if (!prefix.empty())
          for (std::size_t pos; (pos = line.find(prefix)) != std::string::npos;)
            line.erase(pos, prefix.size());
      std::cout << line;
    }
  const int status = pclose(pipe);
  const bool failed = !(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  std::cout << (failed ? "meshtie exited with a non-zero status, as expected\n" :
                         "meshtie exited with status 0 but should have failed\n");
  return failed ? 0 : 1;
}
