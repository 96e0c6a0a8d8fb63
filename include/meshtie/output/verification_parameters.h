/**
 * Subsection `Verification`: exact answers (displacement field, probe
 * values, frequencies, volume) and the limits a run is accepted within. Used
 * by the postprocessing.
 */
#ifndef meshtie_output_verification_parameters_h
#define meshtie_output_verification_parameters_h

#include <deal.II/base/parameter_handler.h>
#include <deal.II/base/symmetric_tensor.h>
#include <deal.II/base/tensor.h>

#include <string>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  /** Subsection `Verification`: exact answers and acceptance limits. */
  struct VerificationParameters
  {
    /** Exact displacement, three expressions; empty if none is known. */
    std::string exact_displacement;
    /** `Frame`: empty (scene coordinates) or the body whose mesh frame the
     * exact displacement, probe points and probe references are written in. */
    std::string  frame;
    double       max_stress_error  = 0;
    double       max_l2_error      = 0;
    double       max_energy_error  = 0;
    unsigned int refinement_cycles = 1;
    double       expected_l2_rate = 0, expected_energy_rate = 0;
    double       rate_tolerance = 0.2;
    /** Reference displacement at each probe point (beam theory, literature). */
    std::vector<Tensor<1, 3>> probe_references;
    double                    probe_tolerance = 0.01;
    /** Reference stress at each probe point (empty: none), and the tolerance on
     * it. */
    std::vector<SymmetricTensor<2, 3>> probe_stress_references;
    double                             stress_reference_tolerance = 0.02;
    /** Bound on the relative deviation of each body's largest von Mises
     * stress from the exact one at its point (0: not checked). */
    double max_von_mises_deviation = 0;
    /** Relative accuracy of the probe references as elasticity answers (0: not
     * exact answers). */
    double reference_accuracy = 0;
    /** 'Effectivity range': low and high bounds of every printed effectivity
     * (empty: none). */
    std::vector<double> effectivity_range;
    /** Known frequencies (Hz) of modes 1, 2, ...; 0 marks a rigid-body mode. */
    std::vector<double> reference_frequencies;
    double              frequency_tolerance = 0.005;
    /** Exact volume of the assembly (0: unknown) and the tolerance on it. */
    double exact_volume = 0, volume_tolerance = 1e-6;
    /** Bound on the static solver's iterations (0: none), entry 'Maximum solver
     * iterations'. */
    unsigned int max_solver_iterations = 0;
    /** Compare the matrix-free operator with the assembled matrix (K v). */
    bool compare_matrix_free = false;

    static void
    declare_parameters(ParameterHandler &prm);
    void
    parse_parameters(ParameterHandler &prm);
    void
    check() const;
  };
} // namespace meshtie

#endif
