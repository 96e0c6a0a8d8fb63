#include <meshtie/base/exit_status.h>

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace meshtie
{
  namespace
  {
    // plain storage: the handler may run after static objects are destroyed
    bool         armed      = false;
    bool         registered = false;
    unsigned int guard_rank = 0;
    char         phase[160] = "";

    void
    guard()
    {
      if (!armed)
        return;
      std::fflush(stdout);
      std::fprintf(stderr,
                   "meshtie: error on MPI rank %u in phase '%s': a library "
                   "ended the process itself (its message, if any, is "
                   "above), so meshtie could not finish the run. This is not "
                   "a problem meshtie checks for: please report the scene.\n",
                   guard_rank,
                   phase[0] != '\0' ? phase : "starting up");
      std::fflush(stderr);
      _exit(exit_internal_error);
    }
  } // namespace

  void
  arm_exit_guard(const unsigned int rank)
  {
    guard_rank = rank;
    armed      = true;
    if (!registered)
      registered = std::atexit(guard) == 0;
  }

  void
  disarm_exit_guard()
  {
    armed = false;
  }

  void
  set_exit_guard_phase(const std::string &name)
  {
    std::strncpy(phase, name.c_str(), sizeof(phase) - 1);
    phase[sizeof(phase) - 1] = '\0';
  }
} // namespace meshtie
