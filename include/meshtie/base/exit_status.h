/**
 * meshtie's exit statuses, one per kind of outcome, so that a batch script
 * or a scheduler's dependency can tell them apart (README, "Exit status"),
 * and the errors that carry the kinds main() cannot tell from the others.
 */
#ifndef meshtie_base_exit_status_h
#define meshtie_base_exit_status_h

#include <meshtie/base/exceptions.h>

#include <string>

namespace meshtie
{
  enum ExitStatus : int
  {
    /** The run completed (and its verification, if it asked for one, passed).
     */
    exit_success = 0,
    /** The scene, its parameters or its files are wrong (InputError): fix the
       input. */
    exit_input_error = 1,
    /** The command line is wrong. */
    exit_usage = 2,
    /** A defect of meshtie or a library below it: please report the scene. */
    exit_internal_error = 3,
    /** A rank ran out of memory: fewer cells or lower orders, or more ranks or
       nodes. */
    exit_out_of_memory = 4,
    /**
     * The computation failed or cannot be trusted (ComputationError): a solve
     * that did not converge or found the system singular, a check of the
     * results (force balance, modes' residuals) that failed, a target
     * accuracy not met within its budget.
     */
    exit_failed_computation = 5,
    /** The results differ from the answer subsection Verification gave
       (VerificationError). */
    exit_failed_verification = 6
  };

  /**
   * A guard against a library that ends the process itself (ML calls exit(1)
   * where its aggregation meets a matrix it cannot coarsen): armed after MPI
   * starts, it names the rank and the phase the run was in, and turns the
   * library's status into exit_internal_error, so that the run never ends
   * with an input error's status and not a word from meshtie. main()
   * disarms it before every return of its own.
   */
  void
  arm_exit_guard(const unsigned int rank);

  /** The run ends by main()'s own return or abort: the guard stays silent. */
  void
  disarm_exit_guard();

  /** The phase named in the guard's message (Simulator::in_phase()). */
  void
  set_exit_guard_phase(const std::string &phase);

  /** A result outside the bounds subsection Verification asks for (exit status
   * 6). */
  class VerificationError : public ComputationError
  {
  public:
    explicit VerificationError(const std::string &message)
      : ComputationError(message)
    {}
  };

  /** A rank out of memory in a phase of the run (exit status 4). */
  class OutOfMemoryError : public PhaseError
  {
  public:
    OutOfMemoryError(const std::string &phase,
                     const std::string &what,
                     const std::string &cause)
      : PhaseError(phase, what, cause)
    {}
  };
} // namespace meshtie

#endif
