/**
 * The warnings of a body about its mesh, material and formulation: what
 * costs accuracy or solver speed without being wrong (Body::warnings).
 */
#include <meshtie/base/format.h>
#include <meshtie/scene/body.h>

#include <sstream>

namespace meshtie
{
  std::string
  Body::warnings() const
  {
    std::ostringstream o;
    // badly shaped cells cost accuracy: say so (inverted and degenerate
    // ones were refused when the mesh was built)
    if (geometry.min_scaled_jacobian < 0.05)
      o << "Warning: body " << parameters.name
        << " has badly shaped cells (smallest scaled Jacobian "
        << num(geometry.min_scaled_jacobian, 2) << ", at the cell around "
        << vec(geometry.worst)
        << "); expect lower accuracy there and slower convergence of the solver.\n";
    // a cell many orders of magnitude thinner than its body (a steep
    // 'Grading', a sliver in a mesh): its stiffness exceeds the body's
    // by that factor, which the residual and the reactions carry, and
    // its corners are close to round-off of the coordinates
    if (geometry.thinnest < 1e-8)
      o << "Warning: body " << parameters.name << " has cells "
        << num(geometry.thinnest, 2)
        << " of its extent thin (the thinnest around "
        << vec(geometry.thinnest_at)
        << "): their stiffness exceeds that of the body's large cells by about the "
           "inverse of that, the solver's residual and the reactions lose as many "
           "digits, and the cell's corners are known only to the round-off of the "
           "coordinates (worse the farther the scene sits from the origin). Grade "
           "less steeply ('Grading' ratios of 1e-6 or more) or mesh that region "
           "with fewer, larger cells.\n";
    // pure displacement elements lock as nu -> 1/2: volumetric strain
    // is over-constrained (measured on the tied Lame tubes at nu =
    // 0.4999, p = 2 | 3: L2 error 8.4e-2 against 2.4e-4 with the mixed
    // formulation, and 1264 AMG-CG iterations against 43)
    if (material.poissons_ratio > 0.49 && !material.mixed())
      o << "Warning: body " << parameters.name
        << " is nearly incompressible (nu = " << material.poissons_ratio
        << ") with p = " << parameters.fe_degree
        << " and 'Formulation = displacement': displacement elements lock (too "
           "stiff, stresses oscillate; worst at low order), and AMG-CG needs many more "
           "iterations than for nu = 0.3. Use 'Formulation = mixed' (or automatic) in "
           "subsection 'Material "
        << parameters.material << "'.\n";
    // Q1-P0 passes no inf-sup condition (measured: 310 iterations at nu =
    // 0.4999 on the clamped cube against 36 for Q2-P1)
    if (material.mixed() && parameters.fe_degree == 1)
      o << "Warning: body " << parameters.name
        << " has the mixed u-p formulation with p = 1 (Q1 displacements, a constant "
           "pressure per cell): free of locking but not inf-sup stable, so its "
           "pressure and stresses can oscillate from cell to cell and the iterative "
           "solver slows down as nu approaches 0.5. Use 'Polynomial degree' 2 or more "
           "there.\n";
    return o.str();
  }
} // namespace meshtie
