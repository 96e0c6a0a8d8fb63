/**
 * Subsection `Error estimate`: how a static run estimates its own
 * discretisation error (output/error_estimate.h); declared and parsed next
 * to the estimate.
 */
#ifndef meshtie_output_error_estimate_parameters_h
#define meshtie_output_error_estimate_parameters_h

#include <deal.II/base/parameter_handler.h>

namespace meshtie
{
  using namespace dealii;

  /** Subsection `Error estimate`. */
  struct ErrorEstimateParameters
  {
    enum class Method
    {
      /** p-hierarchical where every body has p < 8, else none (said why). */
      automatic,
      p_hierarchical,
      none
    };
    Method method = Method::automatic;
    /** Whether a modal analysis is estimated too (a second eigen-solve at p +
     * 1). */
    bool modes = true;
    /**
     * How the modal estimate solves the eigen-problem at p + 1: a subspace
     * iteration from the modes at p (a few block solves), or a whole
     * eigen-solve from a random start.
     */
    bool modes_by_subspace_iteration = true;

    static void
    declare_parameters(ParameterHandler &prm);
    void
    parse_parameters(ParameterHandler &prm);
  };
} // namespace meshtie

#endif
