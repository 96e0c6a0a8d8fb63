/**
 * Errors that meshtie reports to its user.
 *
 * An InputError is raised for a problem in the scene that every MPI rank
 * detects in the same way (a parameter out of range, a missing mesh file, a
 * boundary id the mesh does not have, ...). main() prints it once, on rank 0,
 * and every rank exits with a non-zero status. Any other exception is printed
 * by the rank that caught it and the job is aborted.
 */
#ifndef meshtie_base_exceptions_h
#define meshtie_base_exceptions_h

#include <stdexcept>
#include <string>

namespace meshtie
{
  /**
   * A user-caused, collectively detected error. The message says what was
   * found, what was expected and how to fix it.
   */
  class InputError : public std::runtime_error
  {
  public:
    explicit InputError(const std::string &message)
      : std::runtime_error(message)
    {}
  };

  /**
   * A failed or untrustworthy computation (unconverged or singular solve,
   * failed verification check) that every rank detects collectively.
   */
  class ComputationError : public std::runtime_error
  {
  public:
    explicit ComputationError(const std::string &message)
      : std::runtime_error(message)
    {}
  };

  /**
   * An exception from deal.II, Trilinos or the standard library that escaped
   * a phase of the run (memory exhausted, or a bug), raised on the rank that
   * met it: main() prints it there with the phase and the likely cause and
   * aborts the job, since the other ranks may be waiting in a collective call.
   */
  class PhaseError : public std::runtime_error
  {
  public:
    PhaseError(const std::string &phase,
               const std::string &what,
               const std::string &cause)
      : std::runtime_error("in phase '" + phase + "': " + what +
                           (cause.empty() ? "" : " " + cause))
    {}
  };

/**
 * Throw an InputError with the given message if the condition fails. Unlike
 * deal.II's Assert this is never compiled out.
 */
#define MESHTIE_REQUIRE(cond, message)        \
  do                                          \
    {                                         \
      if (!(cond))                            \
        throw ::meshtie::InputError(message); \
    }                                         \
  while (false)

} // namespace meshtie

#endif
