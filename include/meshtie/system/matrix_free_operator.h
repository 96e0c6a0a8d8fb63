/**
 * The stiffness operator of the assembly without a matrix: every body keeps
 * a deal.II MatrixFree object on its own triangulation, mapping and FE_Q(p)
 * (sum factorization on Gauss points, the same quadrature as the assembled
 * matrix), and the product with the condensed global system is
 *
 *   y = C^T K C x   (unconstrained rows),   y_i = d_i x_i   (constrained rows),
 *
 * where C is the one AffineConstraints object of the system (ties and
 * Dirichlet conditions, homogeneous part): distribute the constrained values
 * from their masters, apply every body's cell operator, and condense the
 * constrained rows onto their masters. This is the matrix that
 * AffineConstraints::distribute_local_to_global() assembles, to round-off,
 * at a fraction of its memory (no stiffness matrix is stored).
 */
#ifndef meshtie_system_matrix_free_operator_h
#define meshtie_system_matrix_free_operator_h

#include <deal.II/base/vectorization.h>

#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <meshtie/system/elastic_system.h>

#include <functional>
#include <memory>
#include <vector>

DEAL_II_NAMESPACE_OPEN
// declared here so that users of the operator do not compile matrix_free.h
template <int dim, typename Number, typename VectorizedArrayType>
class MatrixFree;
DEAL_II_NAMESPACE_CLOSE

namespace meshtie
{
  class MatrixFreeElasticOperator
  {
  public:
    using Vector      = TrilinosWrappers::MPI::Vector;
    using LocalVector = LinearAlgebra::distributed::Vector<double>;

    /** Set up the MatrixFree data of every body (the bodies' final geometry).
     */
    explicit MatrixFreeElasticOperator(const ElasticSystem &system);
    ~MatrixFreeElasticOperator();

    /** y = A x (the condensed system; constrained rows y_i = d_i x_i). */
    void
    vmult(Vector &y, const Vector &x) const;

    /**
     * Add a mass term for the shifted operators of a modal analysis: from
     * now on vmult() applies C^T (K + factor M) C. The mass is the spectral
     * (GLL-lumped, diagonal) one if @p lumped, else the consistent one on
     * the operator's Gauss points (in the cell loop), with each body's
     * density. The same M as ElasticSystem::assemble_mass().
     */
    void
    set_mass(const bool lumped, const double factor);

    /** y = C^T M C x, the constrained rows 0 (after set_mass()). */
    void
    vmult_mass(Vector &y, const Vector &x) const;

    /** The factor of the mass term in vmult() (0 without set_mass()). */
    double
    mass_factor() const
    {
      return mass_coefficient;
    }

    /**
     * The diagonal of M before condensation, at the owned and ghost entries
     * of the global vector (after set_mass()): the lumped mass itself, or
     * rho times the integral of phi_i^2 for the consistent one.
     */
    const LocalVector &
    mass_diagonal() const
    {
      return mass_diag;
    }

    /**
     * The diagonal d_i of the constrained rows, taken from @p matrix (the
     * low-order refined matrix, so that its AMG sees the same decoupled
     * rows); 1 times the mean diagonal scale of the body until then.
     */
    void
    set_constrained_diagonal(const TrilinosWrappers::SparseMatrix &matrix);
    /** The same from a vector of diagonal entries (owned rows). */
    void
    set_constrained_diagonal(const Vector &diagonal);

    /**
     * The right-hand side of the condensed system from the condensed load
     * vector @p condensed_loads: subtract C^T K u_0, where u_0 carries the
     * inhomogeneities of the constraints (prescribed displacements), and put
     * d_i g_i on the constrained rows (g_i: the inhomogeneity).
     */
    void
    condensed_rhs(Vector &rhs) const;

    /** rhs_i = d_i g_i on the constrained rows (after
     * set_constrained_diagonal()). */
    void
    set_constrained_rows(Vector &rhs) const;

    /**
     * |A v| / |v| for a fixed vector v that is no rigid motion: a size of
     * the operator, to check that it is finite and nonzero.
     */
    double
    norm_estimate() const;

    /**
     * y = sum over the bodies b of kernel(b, x_b) at the unconstrained rows,
     * y_i = 0 at the constrained ones: x_b is the body's vector of @p x with
     * the constrained entries zero (owned and ghost entries set), and the
     * kernel adds its result into the body's vector dst (zero on entry; a
     * MatrixFree cell loop with its compress). A cell-wise preconditioner
     * runs on the operator's own body vectors this way.
     */
    using BodyKernel = std::function<
      void(unsigned int b, LocalVector &dst, const LocalVector &src)>;
    void
    apply_cellwise(Vector &y, const Vector &x, const BodyKernel &kernel) const;

    /** The MatrixFree data of body @p b. */
    const MatrixFree<3, double, VectorizedArray<double>> &
    body_matrix_free(const unsigned int b) const
    {
      return *matrix_free[b];
    }

    /** Bytes held by the MatrixFree data and the work vectors on this rank. */
    std::size_t
    memory_consumption() const;


  private:
    const ElasticSystem &system;
    /** One MatrixFree per body and its vectors (body numbering). */
    std::vector<std::unique_ptr<MatrixFree<3, double, VectorizedArray<double>>>>
                                     matrix_free;
    mutable std::vector<LocalVector> body_src, body_dst;
    /** Per body, per entry of the body vector: the position in the global
     * vector. */
    std::vector<std::vector<unsigned int>> body_to_global;
    /** Per body: number of its owned entries (they come first). */
    std::vector<unsigned int> body_owned;
    /** Global vectors with ghosts at the relevant DoFs (masters of every known
     * line). */
    mutable LocalVector global_src, global_dst;
    /**
     * The constraints with local positions: for every constrained entry of
     * the global vector (owned or ghost) its position, and its entries
     * (positions and coefficients) in CSR form; inhomogeneities per line.
     */
    std::vector<unsigned int> line_row;
    std::vector<unsigned int> line_start;
    std::vector<unsigned int> entry_column;
    std::vector<double>       entry_value;
    std::vector<double>       line_inhomogeneity;
    /** Owned constrained rows (owned positions) and their diagonals d_i. */
    std::vector<unsigned int> owned_constrained;
    std::vector<double>       constrained_diagonal;
    std::vector<double>       owned_inhomogeneity;

    /** Mass term (set_mass()): its factor, lumped or consistent, the diagonal
     * of M. */
    double      mass_coefficient = 0;
    bool        lumped           = true;
    LocalVector mass_diag;

    /**
     * global_dst = C^T (k K + m M) global_src (owned rows; constrained rows
     * left as they are), with k 0 or 1.
     */
    void
    apply_and_condense(const double k = 1., const double m = 0.) const;
    void
    apply_body(const unsigned int b, const double k, const double m) const;
    /** body_src[b] from global_src (owned and ghost entries; ghost state set).
     */
    LocalVector &
    gather_body(const unsigned int b) const;
    /** global_dst += body_dst[b] at the body's owned entries. */
    void
    scatter_body(const unsigned int b) const;
    /** global_src: the owned entries of @p x, ghosts, the constrained entries
     * from their masters. */
    void
    distribute(const Vector &x) const;
  };
} // namespace meshtie

#endif
