/**
 * The linear elastic system of the whole assembly: the global DoF map over
 * all bodies, the single AffineConstraints object (Dirichlet conditions and,
 * later, tie constraints), the Trilinos stiffness matrix and load vector,
 * and the cell-level assembly that postprocessing reuses for reactions.
 */
#ifndef meshtie_system_elastic_system_h
#define meshtie_system_elastic_system_h

#include <deal.II/base/function_parser.h>
#include <deal.II/base/quadrature.h>

#include <deal.II/grid/cell_id.h>

#include <deal.II/lac/affine_constraints.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/la_parallel_vector.h>
#include <deal.II/lac/trilinos_sparse_matrix.h>
#include <deal.II/lac/trilinos_vector.h>

#include <meshtie/scene/body.h>
#include <meshtie/scene/dof_map.h>
#include <meshtie/scene/point_location.h>
#include <meshtie/ties/tie_line.h>

#include <map>
#include <memory>
#include <set>

namespace meshtie
{
  using namespace dealii;

  /** The loads and prescribed displacements of one body, as functions. */
  struct BodyLoads
  {
    /** Force per volume (body force plus density times gravity); null if zero.
     */
    std::unique_ptr<FunctionParser<3>> body_force;
    Tensor<1, 3>                       gravity_force;
    /** Traction per boundary id. */
    std::map<types::boundary_id, std::unique_ptr<FunctionParser<3>>> traction;
    /** Pressure per boundary id. */
    std::map<types::boundary_id, std::unique_ptr<FunctionParser<3>>> pressure;
    /** Prescribed displacement (and component mask) per boundary id. */
    std::map<types::boundary_id,
             std::pair<std::unique_ptr<FunctionParser<3>>, ComponentMask>>
      dirichlet;
    /** Boundary ids with u . n = 0 (after the prescribed displacements). */
    std::set<types::boundary_id> normal_displacement;
    /**
     * Point forces on the cells this rank owns: per cell, the point in
     * reference coordinates and the force.
     */
    std::map<CellId, std::vector<std::pair<Point<3>, Tensor<1, 3>>>>
      point_forces;
  };

  struct AssemblyScratch;
  class MatrixFreeElasticOperator;
  class PressureBlocks;

  /**
   * The pressure blocks of one cell of a body with the mixed u-p formulation:
   * M = (q_a, q_b) and B = (q_a, div N_i) for the P_{p-1} basis q (FE_DGP).
   */
  struct CellDilatation
  {
    FullMatrix<double> m, b;
  };

  /**
   * The quadrature of a mass matrix of degree @p degree: Gauss-Lobatto
   * points on the nodes (the spectral, diagonal mass) if @p lumped, else
   * Gauss with degree + 1 points per direction (the consistent mass).
   * The assembled mass, the matrix-free mass term and the modal
   * postprocessing integrate with it, so that they agree.
   */
  Quadrature<3>
  mass_quadrature(const unsigned int degree, const bool lumped);

  class ElasticSystem
  {
  public:
    /** @p gravity: the acceleration of 'Gravity' (length / time^2), times each
     * body's density a load. */
    ElasticSystem(std::vector<std::unique_ptr<Body>> &bodies,
                  const Tensor<1, 3>                 &gravity,
                  const MPI_Comm                      comm,
                  const std::vector<PointForce>      &point_forces = {});
    ~ElasticSystem();

    /** Distribute DoFs of all bodies and build the global map and nodal data.
     */
    void
    setup_dofs();
    /** Support points and components of the owned DoFs (again after moving
     * nodes). */
    void
    compute_nodal_data();
    /** Take the prescribed displacements' common translation out of the
     * constraints (translation). */
    void
    remove_translation();
    /**
     * Dirichlet (and hanging-node) conditions of all bodies, closed, in
     * `dirichlet`. Two prescribed displacements that give one DoF different
     * values (supports meeting on an edge) are an InputError with the place.
     */
    void
    setup_dirichlet(const bool homogeneous = false);
    /**
     * The one AffineConstraints object: the Dirichlet conditions and the tie
     * lines, made consistent across ranks (the master DoFs of every
     * constraint become locally relevant) and closed.
     */
    void
    setup_constraints(const std::vector<TieLine> &tie_lines);
    /**
     * The translation taken out of the prescribed displacements (0: none):
     * where their values share a translation more than 10 x their spread (a
     * linear field in absolute coordinates on a scene far from the origin),
     * the closed constraints prescribe u - translation, the solve finds that
     * (a translation strains nothing and every tie reproduces it) and
     * add_translation() adds it back. Without it a residual relative to the
     * loads that the translation makes is relative to the wrong scale: the
     * patch test shifted by 1e4 came out with an energy error of 4e-5 from a
     * relative residual of 5e-10.
     */
    Tensor<1, 3> translation;
    /** u += translation at every owned DoF (a solution of the constraints
     * above). */
    void
    add_translation(TrilinosWrappers::MPI::Vector &u) const;
    /**
     * Set every inhomogeneity of the closed constraints to zero (prescribed
     * displacements become supports): a modal analysis after a static one on
     * the same system. The stiffness matrix does not depend on them.
     */
    void
    make_constraints_homogeneous();
    /** Sparsity pattern and matrix/vector layout. */
    void
    setup_matrix();
    /**
     * Assemble stiffness and loads with constraints eliminated. Bodies with
     * the mixed formulation get Kbar (the pressure eliminated cell by cell),
     * or, with @p pressure_blocks, only their shear part A in `matrix` and the
     * pressure blocks in `pressure` (for the saddle-point solve).
     */
    void
    assemble(const bool pressure_blocks = false);
    /**
     * Without a stiffness matrix: set up the matrix-free operator of every
     * body (in `matrix_free`) and assemble the condensed loads, the
     * prescribed displacements moved to the right-hand side through the
     * operator.
     */
    void
    assemble_matrix_free();

    /**
     * Assemble the mass matrix (density times the L2 product), consistent
     * (Gauss) or spectral (Gauss-Lobatto, diagonal), with the same
     * constraints eliminated; the diagonal of constrained rows is set to 0 so
     * that their artificial eigenvalues go to infinity.
     */
    void
    assemble_mass(const bool                      lumped,
                  TrilinosWrappers::SparseMatrix &mass) const;

    /**
     * Element stiffness and load of one cell (no constraints applied). For a
     * body with the mixed formulation: Kbar = A + lambda B^T M^-1 B, or with
     * @p split only A, the pressure blocks going to @p split.
     */
    void
    cell_matrix_and_rhs(const Body                                &body,
                        const DoFHandler<3>::active_cell_iterator &cell,
                        FullMatrix<double>                        &k,
                        Vector<double>                            &f,
                        const bool                                 want_matrix,
                        CellDilatation *split = nullptr) const;

    /** Whether body @p b has the mixed u-p formulation (its material's
     * 'Formulation'). */
    bool
    mixed(const unsigned int b) const;
    /** Whether any body has it. */
    bool
    any_mixed() const;
    /** Pressure DoFs per cell of a mixed body: dim P_{p-1} = p (p + 1) (p + 2)
     * / 6. */
    unsigned int
    n_pressure_dofs_per_cell(const unsigned int b) const;
    /**
     * The dilatation of a cell of a mixed body as the stress sees it,
     * Pi(div u) = sum_a c_a q_a, from the cell's displacement values @p
     * u_local.
     */
    void
    cell_dilatation(const Body                                &body,
                    const DoFHandler<3>::active_cell_iterator &cell,
                    const Vector<double>                      &u_local,
                    Vector<double>                            &c) const;
    /** sum_a c_a q_a at the point @p unit of the reference cell. */
    double
    dilatation_value(const Body           &body,
                     const Vector<double> &c,
                     const Point<3>       &unit) const;

    /** Copy the part of a global vector that belongs to body @p b into a
     * ghosted body vector. */
    void
    extract_body_vector(
      const TrilinosWrappers::MPI::Vector        &global,
      const unsigned int                          b,
      LinearAlgebra::distributed::Vector<double> &body_vector) const;

    std::vector<std::unique_ptr<Body>> &bodies;
    /** The acceleration of gravity ('Gravity'). */
    const Tensor<1, 3> gravity;
    const MPI_Comm     comm;
    /** 'Point forces' (scene coordinates). */
    const std::vector<PointForce> point_forces;
    /**
     * The body that holds each point force, found on the bodies' final
     * geometry when the system is assembled.
     */
    std::vector<unsigned int> point_force_bodies;

    GlobalDoFMap           dof_map;
    std::vector<NodalData> nodal_data;
    std::vector<BodyLoads> loads;
    /**
     * The hanging-node DoFs ('Local refinement'), global, the locally
     * relevant ones, each with its line as made, before the constraints were
     * closed (global masters, a master on a support too): the force a hanging
     * DoF receives goes to its masters whole, and the ties look up which slave
     * DoFs hang.
     */
    std::map<types::global_dof_index,
             std::vector<std::pair<types::global_dof_index, double>>>
      hanging_lines;
    /** Dirichlet conditions only (for the tie search and the support check). */
    AffineConstraints<double> dirichlet;
    /** Dirichlet conditions and ties: the constraints of the system. */
    AffineConstraints<double> constraints;
    types::global_dof_index   n_dirichlet_constraints = 0;
    types::global_dof_index   n_tie_constraints       = 0;
    /** Locally relevant DoFs including the masters of all known constraints. */
    IndexSet relevant_dofs;
    /** The assembled stiffness matrix (empty when the system is matrix-free).
     */
    TrilinosWrappers::SparseMatrix matrix;
    /** The stiffness operator without a matrix, if the solver asked for one. */
    std::unique_ptr<MatrixFreeElasticOperator> matrix_free;
    /** The saddle-point blocks of the mixed bodies, if assemble() was asked for
     * them. */
    std::unique_ptr<PressureBlocks> pressure;
    TrilinosWrappers::MPI::Vector   rhs;

  private:
    /** A DoF two prescribed displacements give different values. */
    struct Contradiction
    {
      types::global_dof_index dof;
      types::boundary_id      first_id;
      double                  first_value;
      types::boundary_id      second_id;
      double                  second_value;
    };
    /** Throw (collectively) an InputError naming the first of @p clashes of
     * body @p b that differ by more than round-off of @p largest, the largest
     * prescribed value. */
    void
    check_contradictions(const unsigned int                b,
                         const std::vector<Contradiction> &clashes,
                         const double                      largest) const;
    /** FEValues of every body for cell_matrix_and_rhs(), on the final geometry.
     */
    void
    reset_scratch();
    /** Per body, FEValues reused by cell_matrix_and_rhs(). */
    std::vector<std::unique_ptr<AssemblyScratch>> scratch;
  };
} // namespace meshtie

#endif
