#include <deal.II/base/mpi.h>
#include <deal.II/base/symmetric_tensor.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/base/format.h>
#include <meshtie/scene/memory_estimate.h>
#include <meshtie/scene/mesh_check.h>
#include <meshtie/scene/volume_overlap.h>
#include <meshtie/solvers/modal_solver.h>
#include <meshtie/solvers/solver_plan.h>
#include <meshtie/solvers/static_solver.h>
#include <meshtie/system/matrix_free_operator.h>
#include <meshtie/system/pressure_blocks.h>
#include <meshtie/system/rigid_modes.h>

#include <algorithm>
#include <sstream>

#include "cycle.h"

// The phases of a cycle that build the scene: meshes, DoFs and Dirichlet
// conditions, ties (and their report), the support check, the stiffness
// matrix and loads (checked for values double precision cannot carry).
namespace meshtie
{
  MemoryBudget
  Simulator::memory_budget() const
  {
    const bool any_mixed =
      std::any_of(parameters.bodies.begin(),
                  parameters.bodies.end(),
                  [&](const BodyParameters &bp) {
                    return parameters.material_of(bp).mixed();
                  });
    MemoryBudget      budget    = planned_memory_budget(parameters.solver,
                                                parameters.modes,
                                                parameters.statics,
                                                parameters.modal,
                                                any_mixed);
    const MemoryLimit available = available_memory(comm);
    budget.available            = available.bytes;
    budget.available_source     = available.source;
    budget.quiet                = parameters.test_mode;
    return budget;
  }

  void
  Simulator::check_total_memory(
    const std::vector<std::unique_ptr<Body>> &bodies,
    MemoryBudget                             &budget)
  {
    // all bodies together against the memory of the run (each alone was
    // checked before its mesh was refined)
    double need       = 0;
    budget.total_dofs = 0;
    for (const auto &body : bodies)
      budget.total_dofs +=
        estimated_dofs(body->estimated_cells, body->fe.degree);
    for (const auto &body : bodies)
      need +=
        estimated_static_bytes(body->estimated_cells, body->fe.degree, budget);
    if (budget.available > 0 && need > budget.available)
      throw InputError(
        "the bodies together need about " + num(need / 1e9, 3) +
        " GB (an estimate), more than the ranks of this run have" +
        (budget.quiet ? std::string() :
                        " (" + num(budget.available / 1e9, 3) +
                          " GB available: " + budget.available_source + ")") +
        ". " +
        memory_advice(budget,
                      budget.total_dofs,
                      "fewer 'Global refinements', coarser meshes or lower "
                      "degrees"));
    if (!parameters.test_mode)
      pcout << "Memory estimate: " << num(need / 1e9, 3) << " GB of "
            << num(budget.available / 1e9, 3) << " GB available ("
            << budget.available_source << ")\n";
  }

  void
  Simulator::build_bodies(Cycle &cy)
  {
    auto  &bodies = cy.bodies;
    Json  &phases = cy.phases;
    Timer &timer  = cy.timer;
    try
      {
        TimerOutput::Scope scope(timer_output, "Build meshes");
        MemoryBudget       budget = memory_budget();
        for (unsigned int b = 0; b < parameters.bodies.size(); ++b)
          {
            BodyParameters bp = parameters.bodies[b];
            bp.fe_degree +=
              cy.degree_increment +
              (cy.degree_increase.empty() ? 0 : cy.degree_increase[b]);
            if (b < cy.grading.size() && !cy.grading[b].empty())
              bp.mesh.grading = cy.grading[b];
            if (b < cy.subdivisions.size() && cy.subdivisions[b][0] > 0)
              bp.mesh.subdivisions = cy.subdivisions[b];
            bodies.push_back(
              std::make_unique<Body>(bp,
                                     parameters.material_of(bp),
                                     b,
                                     cy.global_refinements,
                                     budget,
                                     comm,
                                     cy.adaptive.empty() ?
                                       std::vector<AdaptiveStep>() :
                                       cy.adaptive[b]));
            // every boundary id named in a condition or in 'Contact
            // surfaces' must exist in the mesh
            const auto ids = bodies.back()->boundary_ids();
            for (const auto &bc : bp.boundary_conditions)
              require_boundary_ids(ids,
                                   bc.boundary_ids,
                                   "Body '" + bp.name + "', condition '" +
                                     bc.name + "': the mesh has",
                                   "Fix 'Boundary ids' in subsection "
                                   "'Boundary condition " +
                                     bc.name + "'.");
            const auto surface = parameters.contact.surfaces.find(bp.name);
            if (surface != parameters.contact.surfaces.end())
              require_boundary_ids(
                ids,
                surface->second,
                "Subsection Contact, entry 'Contact surfaces': body '" +
                  bp.name + "' has",
                "Name ids the body has (nothing would be tied there).");
          }
        check_total_memory(bodies, budget);
        // bonded contact ties touching surfaces: overlapping volumes are an
        // error
        check_volume_overlaps(bodies, comm);
      }
    catch (const InputError &e)
      {
        throw InputError("in parameter file '" + parameters.input_file +
                         "': " + e.what());
      }
    end_phase(phases, "Build meshes", timer);
  }

  void
  Simulator::build_system(Cycle &cy)
  {
    auto &bodies              = cy.bodies;
    cy.system                 = std::make_unique<ElasticSystem>(bodies,
                                                parameters.gravity,
                                                comm,
                                                parameters.point_forces);
    ElasticSystem     &system = *cy.system;
    Json              &c      = cy.json;
    Json              &phases = cy.phases;
    Timer             &timer  = cy.timer;
    const unsigned int cycle  = cy.index;
    {
      TimerOutput::Scope scope(timer_output, "Distribute DoFs");
      system.setup_dofs();
    }
    end_phase(phases, "Distribute DoFs", timer);
    Json    jbodies      = Json::array();
    double &h_max        = cy.h_max;
    double  total_volume = 0;
    for (const auto &body : bodies)
      {
        double h = 0;
        for (const auto &cell : body->triangulation->active_cell_iterators())
          if (cell->is_locally_owned())
            h = std::max(h, cell->diameter());
        h_max = std::max(h_max, Utilities::MPI::max(h, comm));
        pcout << "Body " << body->parameters.name << ": " << body->n_cells()
              << " cells, p = " << body->parameters.fe_degree << ", mapping Q"
              << body->mapping_degree() << ", " << body->dof_handler.n_dofs()
              << " DoFs";
        const double volume = body->volume(comm);
        total_volume += volume;
        if (!body->curved_elements().empty())
          pcout << ", geometry from the file's " << body->curved_elements()
                << " nodes, volume " << num(volume, 10);
        if (body->n_pieces > 1)
          pcout << ", " << body->n_pieces
                << " disconnected pieces (each is checked for "
                   "supports on its own)";
        if (body->material.mixed())
          pcout << ", mixed u-p formulation (pressure of degree "
                << body->parameters.fe_degree - 1 << " per cell, "
                << cy.system->n_pressure_dofs_per_cell(body->index) *
                     body->n_cells()
                << " pressure DoFs)";
        pcout << '\n';
        if (cycle == 0)
          pcout << body->warnings();
        Json jb;
        jb["name"]           = body->parameters.name;
        jb["cells"]          = static_cast<unsigned long long>(body->n_cells());
        jb["degree"]         = body->parameters.fe_degree;
        jb["mapping_degree"] = body->mapping_degree();
        jb["formulation"] =
          body->material.mixed() ? "mixed u-p" : "displacement";
        jb["dofs"] =
          static_cast<unsigned long long>(body->dof_handler.n_dofs());
        jb["pieces"]              = body->n_pieces;
        jb["volume"]              = volume;
        jb["min_scaled_jacobian"] = body->geometry.min_scaled_jacobian;
        jbodies.push_back(jb);
      }
    c["bodies"] = jbodies;
    c["volume"] = total_volume;
    if (parameters.verification.exact_volume > 0)
      {
        volume_deviation =
          std::abs(total_volume - parameters.verification.exact_volume) /
          parameters.verification.exact_volume;
        pcout << "Volume = " << num(total_volume, 10) << ", exact "
              << num(parameters.verification.exact_volume, 10)
              << ": relative deviation " << num(volume_deviation, 2) << '\n';
      }
    {
      TimerOutput::Scope scope(timer_output, "Build constraints");
      system.setup_dirichlet(!parameters.statics);
    }
    end_phase(phases, "Build constraints", timer);
  }

  void
  Simulator::build_ties(Cycle &cy)
  {
    auto          &bodies = cy.bodies;
    ElasticSystem &system = *cy.system;
    Json          &phases = cy.phases;
    Timer         &timer  = cy.timer;
    cy.ties =
      std::make_unique<Ties>(bodies, system.dof_map, parameters.contact, comm);
    Ties &ties = *cy.ties;
    if (bodies.size() > 1)
      {
        TimerOutput::Scope scope(timer_output, "Build ties");
        try
          {
            // a hanging node on a tied face (local refinement that ends on
            // it) keeps its hanging-node line; master DoFs that hang are
            // chains the one AffineConstraints resolves
            ties.build(
              [&system](const types::global_dof_index i) {
                return system.dirichlet.is_constrained(i);
              },
              [&system](
                const types::global_dof_index i) -> const Ties::HangingLine * {
                const auto it = system.hanging_lines.find(i);
                return it == system.hanging_lines.end() ? nullptr : &it->second;
              });
          }
        catch (const InputError &e)
          {
            throw InputError("in parameter file '" + parameters.input_file +
                             "': " + e.what());
          }
      }
    if (parameters.contact.adjust_slave_nodes && !ties.pairs.empty())
      {
        // move every tied slave node onto its projection
        for (unsigned int b = 0; b < bodies.size(); ++b)
          {
            if (!ties.is_slave(b))
              continue;
            LinearAlgebra::distributed::Vector<double> shift(
              bodies[b]->locally_owned_dofs,
              bodies[b]->locally_relevant_dofs,
              comm);
            for (const auto &node : ties.nodes)
              if (node.body == b && node.tied)
                for (unsigned int c = 0; c < 3; ++c)
                  shift(system.dof_map.owned_to_local(b, node.dofs[c])) =
                    node.projection.point[c] - node.position[c];
            bodies[b]->move_nodes(shift);
          }
        system.compute_nodal_data();
        for (auto &node : ties.nodes)
          if (node.tied)
            {
              node.position   = node.projection.point;
              node.signed_gap = 0;
            }
      }
    end_phase(phases, "Build ties", timer);
    {
      TimerOutput::Scope scope(timer_output, "Build constraints");
      system.setup_constraints(ties.lines);
    }
    end_phase(phases, "Merge constraints", timer);
    report_ties(cy);
  }

  void
  Simulator::check_supports(Cycle &cy)
  {
    const auto          &bodies = cy.bodies;
    const ElasticSystem &system = *cy.system;
    const Ties          &ties   = *cy.ties;
    Json                &phases = cy.phases;
    Timer               &timer  = cy.timer;
    // ---- supports
    unsigned int &expected_rigid_modes = cy.expected_rigid_modes;
    {
      TimerOutput::Scope scope(timer_output, "Check supports");
      const auto free = find_unsupported_groups(system, ties.piece_links());
      // a group named by its bodies, and by the piece where a body has several
      const auto describe = [&bodies](const UnsupportedGroup &g,
                                      const char             *quote) {
        std::ostringstream o;
        o << (g.bodies.size() > 1 ? "tied bodies" : "body");
        for (const auto b : g.bodies)
          {
            o << ' ' << quote << bodies[b]->parameters.name << quote;
            if (bodies[b]->n_pieces > 1)
              for (const auto &p : g.pieces)
                if (p.first == b)
                  o << " (piece " << p.second + 1 << " of "
                    << bodies[b]->n_pieces << ", around "
                    << vec(bodies[b]->piece_centres[p.second]) << ")";
          }
        return o.str();
      };
      for (const auto &g : free)
        expected_rigid_modes += g.free_modes.size();
      cy.free_groups = free;
      if (!free.empty() && !parameters.statics)
        {
          pcout
            << "Supports: " << expected_rigid_modes
            << " rigid-body motions are free (expected as zero-frequency modes):";
          for (const auto &g : free)
            {
              pcout << " [" << describe(g, "") << ": " << g.free_modes.size()
                    << "]";
            }
          pcout << '\n';
        }
      else if (!free.empty())
        {
          std::ostringstream o;
          o << "the scene is not held against rigid-body motion, so the "
               "static problem has no unique solution:";
          for (const auto &g : free)
            {
              o << "\n  " << describe(g, "'") << " can move freely ("
                << g.free_modes.size() << " mode"
                << (g.free_modes.size() > 1 ? "s" : "") << "):";
              for (unsigned int m = 0; m < g.free_modes.size(); ++m)
                o << (m ? "," : "") << ' ' << g.free_modes[m];
              if (g.bodies.size() == 1 && bodies[g.bodies[0]]->n_pieces > 1)
                o << "\n  (a body of several disconnected pieces: every piece must be held "
                     "by supports or ties of its own; ties join bodies, not the pieces of one "
                     "body)";
              else if (g.bodies.size() == 1 && bodies.size() > 1)
                o << "\n  (it is tied to no other body: no boundary of another body lies "
                     "within the gap tolerance of subsection Contact)";
            }
          o << "\nAdd 'fixed' or 'displacement' boundary conditions that "
               "suppress these motions.";
          throw InputError(o.str());
        }
      else
        pcout << "Supports: every "
              << (ties.pairs.empty() ? "body" : "group of tied bodies")
              << " is held against all 6 rigid-body motions\n";
    }
    end_phase(phases, "Check supports", timer);
  }

  namespace
  {
    /**
     * K v of the assembled matrix against the matrix-free operator for a
     * vector v that is no rigid motion (Verification/Compare matrix-free
     * operator); the run fails above 1e-12.
     */
    void
    compare_matrix_free(const ElasticSystem &system, Json &c)
    {
      MatrixFreeElasticOperator op(system);
      op.set_constrained_diagonal(system.matrix);
      TrilinosWrappers::MPI::Vector v(system.dof_map.locally_owned,
                                      system.comm),
        k_v(v), a_v(v);
      for (const auto i : system.dof_map.locally_owned)
        v(i) = std::sin(0.37 * i) + 0.5 * std::cos(0.011 * i);
      system.matrix.vmult(k_v, v);
      op.vmult(a_v, v);
      a_v -= k_v;
      const double       difference = a_v.l2_norm() / k_v.l2_norm();
      ConditionalOStream pcout(std::cout,
                               Utilities::MPI::this_mpi_process(system.comm) ==
                                 0);
      pcout
        << "Matrix-free operator vs assembled matrix: relative difference of K v "
        << num_or_below(difference, 1e-13, 2) << " (limit 1e-12)\n";
      c["matrix_free_difference"] = difference;
      if (!(difference <= 1e-12))
        throw ComputationError(
          "the matrix-free operator and the assembled stiffness matrix "
          "differ by " +
          num(difference, 3) +
          " relative in K v, more "
          "than 1e-12 (Verification/Compare matrix-free operator): a "
          "defect of meshtie for this scene.");
    }

    /**
     * Loads and geometry that double precision cannot carry: an infinite,
     * NaN or overflowing traction, pressure, body force or prescribed
     * displacement, or a scene so small or large that its element integrals
     * overflow. Throws an InputError naming parameter file @p input_file.
     */
    void
    require_finite_system(const ElasticSystem &system,
                          const bool           matrix_free,
                          const std::string   &input_file)
    {
      const double f_norm = system.rhs.l2_norm(),
                   k_norm = matrix_free ? system.matrix_free->norm_estimate() :
                                          system.matrix.frobenius_norm();
      if (!std::isfinite(k_norm) || !(k_norm > 0))
        throw InputError(
          "in parameter file '" + input_file + "': the stiffness matrix has " +
          (std::isfinite(k_norm) ? "no nonzero entries" :
                                   "entries "
                                   "that are infinite or NaN") +
          ". Check that Young's moduli and the scene's size are finite numbers that double "
          "precision can square (lengths between about 1e-100 and 1e100).");
      if (!std::isfinite(f_norm) || f_norm > 1e200 * std::max(k_norm, 1e-300))
        throw InputError(
          "in parameter file '" + input_file +
          "': the load vector is infinite, NaN or beyond what a solve can "
          "carry (" +
          (std::isfinite(f_norm) ? "norm " + num(f_norm, 3) :
                                   std::string("not finite")) +
          "): a traction, pressure, body force, gravity or prescribed "
          "displacement evaluates to inf or NaN, or is near the largest "
          "double (1e308). Check the expressions of the loads.");
    }
  } // namespace

  void
  Simulator::assemble_system(Cycle &cy)
  {
    ElasticSystem &system = *cy.system;
    Json          &c      = cy.json;
    Json          &phases = cy.phases;
    Timer         &timer  = cy.timer;

    cy.plan                = make_solver_plan(system,
                               parameters.solver,
                               parameters.modes,
                               parameters.statics,
                               parameters.modal,
                               cy.force_matrix_free);
    const bool matrix_free = cy.plan.op == SolverPlan::Operator::matrix_free;
    // (test mode: only when it changes the solver, the references stay short)
    if (parameters.solver.type == SolverParameters::Type::automatic &&
        parameters.statics && !cy.force_matrix_free &&
        (matrix_free || !parameters.test_mode))
      pcout << "Stiffness operator: "
            << (matrix_free ? "matrix-free" : "assembled matrix")
            << " (automatic: " << cy.plan.static_reason << ")\n";
    if (!parameters.statics &&
        parameters.modes.inner_solver ==
          ModalParameters::InnerSolver::automatic &&
        (matrix_free || !parameters.test_mode))
      pcout << "Stiffness and mass: "
            << (matrix_free ? "matrix-free" : "assembled matrices")
            << " (automatic: " << cy.plan.modal_reason << ")\n";
    // a line before each long phase, so that a batch log shows where a run
    // is (not in test mode: the reference outputs hold results only)
    if (matrix_free)
      {
        if (!parameters.test_mode)
          pcout << "Setting up the matrix-free operator and the loads ..."
                << std::endl;
        TimerOutput::Scope scope(timer_output, "Matrix-free operator");
        system.assemble_matrix_free();
        end_phase(phases, "Matrix-free operator and loads", timer);
      }
    else
      {
        if (!parameters.test_mode)
          pcout << "Assembling the stiffness matrix ..." << std::endl;
        {
          TimerOutput::Scope scope(timer_output, "Setup matrix");
          system.setup_matrix();
        }
        end_phase(phases, "Setup matrix", timer);
        {
          TimerOutput::Scope scope(timer_output, "Assemble stiffness");
          // the mixed formulation's saddle point for an iterative static
          // solve (the direct solver takes Kbar; so do the modes, assembled
          // again after the static solve if it had the saddle point)
          system.assemble(cy.plan.static_method ==
                            SolverPlan::StaticMethod::amg_cg &&
                          system.any_mixed());
        }
        end_phase(phases, "Assemble stiffness", timer);
        if (parameters.verification.compare_matrix_free &&
            cy.degree_increment == 0)
          compare_matrix_free(system, c);
      }
    require_finite_system(system, matrix_free, parameters.input_file);
    c["stiffness_operator"] = matrix_free ? "matrix-free" : "assembled";
    if (matrix_free)
      c["matrix_free_memory_mb"] =
        Utilities::MPI::sum(system.matrix_free->memory_consumption() / 1048576.,
                            comm);
    else
      c["matrix_nonzeros"] =
        static_cast<unsigned long long>(system.matrix.n_nonzero_elements());
    if (system.pressure)
      {
        c["pressure_dofs"] =
          static_cast<unsigned long long>(system.pressure->n_dofs());
        c["pressure_blocks_memory_mb"] =
          Utilities::MPI::sum(system.pressure->memory_consumption() / 1048576.,
                              comm);
      }
  }
} // namespace meshtie
