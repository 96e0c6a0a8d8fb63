#include <deal.II/base/mpi.h>

#include <deal.II/lac/lapack_full_matrix.h>

#include <meshtie/system/rigid_modes.h>

#include <Epetra_MultiVector.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <numeric>
#include <sstream>

namespace meshtie
{
  double
  rigid_mode_value(const unsigned int mode,
                   const unsigned int component,
                   const Point<3>    &p,
                   const Point<3>    &centre,
                   const double       length)
  {
    if (mode < 3)
      return mode == component ? 1. : 0.;
    Tensor<1, 3> axis;
    axis[mode - 3]        = 1.;
    const Tensor<1, 3> r  = (p - centre) / length;
    const Tensor<1, 3> wr = cross_product_3d(axis, r);
    return wr[component];
  }

  std::pair<Point<3>, double>
  assembly_extent(const ElasticSystem &system)
  {
    Point<3> lo = system.bodies[0]->bounding_box.get_boundary_points().first;
    Point<3> hi = system.bodies[0]->bounding_box.get_boundary_points().second;
    for (const auto &body : system.bodies)
      for (unsigned int d = 0; d < 3; ++d)
        {
          lo[d] =
            std::min(lo[d], body->bounding_box.get_boundary_points().first[d]);
          hi[d] =
            std::max(hi[d], body->bounding_box.get_boundary_points().second[d]);
        }
    return {Point<3>((lo + hi) / 2), std::max(hi.distance(lo) / 2, 1e-300)};
  }

  void
  fill_rigid_body_modes(const ElasticSystem &system, Epetra_MultiVector &modes)
  {
    const auto extent = assembly_extent(system);
    const auto first  = system.dof_map.locally_owned.n_elements() > 0 ?
                          system.dof_map.locally_owned.nth_index_in_set(0) :
                          0;
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        const NodalData &nd     = system.nodal_data[b];
        const auto       offset = system.dof_map.first_owned(b) - first;
        for (unsigned int j = 0; j < nd.points.size(); ++j)
          for (unsigned int m = 0; m < 6; ++m)
            modes[m][offset + j] = rigid_mode_value(
              m, nd.components[j], nd.points[j], extent.first, extent.second);
      }
  }

  namespace
  {
    std::string
    describe_mode(const Vector<double> &v)
    {
      static const char *names[6] = {"translation x",
                                     "translation y",
                                     "translation z",
                                     "rotation about x",
                                     "rotation about y",
                                     "rotation about z"};
      std::ostringstream out;
      bool               first = true;
      for (unsigned int m = 0; m < 6; ++m)
        if (std::abs(v[m]) > 0.1)
          {
            if (!first)
              out << " + ";
            if (std::abs(std::abs(v[m]) - 1) > 1e-3)
              out << std::fixed << std::setprecision(2) << std::abs(v[m])
                  << ' ';
            out << names[m];
            first = false;
          }
      return out.str();
    }

    /**
     * The group of every unit (0 .. @p n_units - 1; unit offset[b] + p is
     * piece p of body b) joined by @p links (body, piece, body, piece), the
     * groups numbered by their first unit.
     */
    std::vector<unsigned int>
    label_groups(const unsigned int                              n_units,
                 const std::vector<unsigned int>                &offset,
                 const std::vector<std::array<unsigned int, 4>> &links)
    {
      std::vector<unsigned int> parent(n_units);
      std::iota(parent.begin(), parent.end(), 0u);
      const auto find = [&parent](unsigned int u) {
        while (parent[u] != u)
          u = parent[u] = parent[parent[u]];
        return u;
      };
      for (const auto &l : links)
        parent[find(offset[l[0]] + l[1])] = find(offset[l[2]] + l[3]);
      std::vector<unsigned int> group_of_unit(n_units), label(n_units, ~0u);
      unsigned int              n_groups = 0;
      for (unsigned int u = 0; u < n_units; ++u)
        {
          const unsigned int r = find(u);
          if (label[r] == ~0u)
            label[r] = n_groups++;
          group_of_unit[u] = label[r];
        }
      return group_of_unit;
    }

    /** The centre and half diagonal of the bounding box of group @p g. */
    void
    group_box(const ElasticSystem             &system,
              const std::vector<unsigned int> &offset,
              const std::vector<unsigned int> &group_of_unit,
              const unsigned int               g,
              Point<3>                        &centre,
              double                          &size)
    {
      Point<3> lo, hi;
      bool     first = true;
      for (unsigned int b = 0; b < system.bodies.size(); ++b)
        {
          bool in_group = false;
          for (unsigned int p = 0; p < system.bodies[b]->n_pieces; ++p)
            in_group = in_group || group_of_unit[offset[b] + p] == g;
          if (!in_group)
            continue;
          const auto bb = system.bodies[b]->bounding_box.get_boundary_points();
          for (unsigned int d = 0; d < 3; ++d)
            {
              lo[d] = first ? bb.first[d] : std::min(lo[d], bb.first[d]);
              hi[d] = first ? bb.second[d] : std::max(hi[d], bb.second[d]);
            }
          first = false;
        }
      centre = Point<3>((lo + hi) / 2);
      size   = std::max(hi.distance(lo) / 2, 1e-300);
    }
  } // namespace

  std::vector<UnsupportedGroup>
  find_unsupported_groups(const ElasticSystem &system,
                          const std::vector<std::array<unsigned int, 4>> &links)
  {
    // units: the pieces of every body; groups: units joined by ties
    std::vector<unsigned int> offset(system.bodies.size() + 1, 0);
    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      offset[b + 1] = offset[b] + system.bodies[b]->n_pieces;
    const std::vector<unsigned int> group_of_unit =
      label_groups(offset.back(), offset, links);
    const unsigned int n_groups =
      group_of_unit.empty() ?
        0 :
        *std::max_element(group_of_unit.begin(), group_of_unit.end()) + 1;

    std::vector<double>   gram(36 * n_groups, 0.);
    std::vector<Point<3>> centre(n_groups);
    std::vector<double>   size(n_groups, 0.);
    for (unsigned int g = 0; g < n_groups; ++g)
      group_box(system, offset, group_of_unit, g, centre[g], size[g]);

    for (unsigned int b = 0; b < system.bodies.size(); ++b)
      {
        const NodalData &nd    = system.nodal_data[b];
        const auto       first = system.dof_map.first_owned(b);
        for (unsigned int j = 0; j < nd.points.size(); ++j)
          {
            const unsigned int g =
              group_of_unit[offset[b] +
                            system.bodies[b]->piece_of_owned_dof[j]];
            const auto row = first + j;
            if (!system.dirichlet.is_constrained(row))
              continue;
            // the constraint u_row - sum_e a_e u_e = 0 stops a rigid motion
            // by r(row) - sum_e a_e r(e) (u . n = 0 on a face: the normal
            // component); hanging-node lines give 0
            const auto *entries = system.dirichlet.get_constraint_entries(row);
            double      r[6];
            for (unsigned int m = 0; m < 6; ++m)
              r[m] = rigid_mode_value(
                m, nd.components[j], nd.points[j], centre[g], size[g]);
            bool known = true;
            if (entries != nullptr)
              for (const auto &e : *entries)
                {
                  if (e.first < first || e.first >= first + nd.points.size())
                    {
                      known = false; // another rank's DoF: leave the line out
                      break;
                    }
                  const unsigned int k = e.first - first;
                  for (unsigned int m = 0; m < 6; ++m)
                    r[m] -= e.second * rigid_mode_value(m,
                                                        nd.components[k],
                                                        nd.points[k],
                                                        centre[g],
                                                        size[g]);
                }
            if (!known)
              continue;
            // a line every rigid motion satisfies (a hanging node's, whose
            // residual is round-off) holds nothing: left out, so that the
            // round-off of thousands of them (the target mode's local
            // refinement of a free assembly) does not make the trace below
            // look like a support
            double largest = 0;
            for (unsigned int m = 0; m < 6; ++m)
              largest = std::max(largest, std::abs(r[m]));
            if (largest <= 1e-9)
              continue;
            for (unsigned int m = 0; m < 6; ++m)
              for (unsigned int n = 0; n < 6; ++n)
                gram[36 * g + 6 * m + n] += r[m] * r[n];
          }
      }
    Utilities::MPI::sum(gram, system.comm, gram);

    std::vector<UnsupportedGroup> result;
    for (unsigned int g = 0; g < n_groups; ++g)
      {
        LAPACKFullMatrix<double> a(6, 6);
        double                   trace = 0;
        for (unsigned int m = 0; m < 6; ++m)
          {
            for (unsigned int n = 0; n < 6; ++n)
              a(m, n) = gram[36 * g + 6 * m + n];
            trace += a(m, m);
          }
        Vector<double>     eigenvalues;
        FullMatrix<double> eigenvectors;
        a.compute_eigenvalues_symmetric(
          -1e300, 1e300, 0., eigenvalues, eigenvectors);
        UnsupportedGroup group;
        for (unsigned int b = 0; b < system.bodies.size(); ++b)
          {
            bool in_group = false;
            for (unsigned int p = 0; p < system.bodies[b]->n_pieces; ++p)
              if (group_of_unit[offset[b] + p] == g)
                {
                  group.pieces.emplace_back(b, p);
                  in_group = true;
                }
            if (in_group)
              group.bodies.push_back(b);
          }
        for (unsigned int i = 0; i < eigenvalues.size(); ++i)
          if (eigenvalues[i] <= 1e-10 * std::max(trace, 1e-300) || trace == 0)
            {
              Vector<double> v(6);
              for (unsigned int m = 0; m < 6; ++m)
                v[m] = eigenvectors(m, i);
              group.free_modes.push_back(describe_mode(v));
              std::array<double, 6> c;
              for (unsigned int m = 0; m < 6; ++m)
                c[m] = v[m];
              group.free_mode_coefficients.push_back(c);
            }
        group.centre = centre[g];
        group.size   = size[g];
        if (!group.free_modes.empty())
          result.push_back(group);
      }
    return result;
  }

  std::vector<TrilinosWrappers::MPI::Vector>
  free_rigid_motions(const ElasticSystem                 &system,
                     const std::vector<UnsupportedGroup> &groups)
  {
    std::vector<TrilinosWrappers::MPI::Vector> result;
    for (const auto &g : groups)
      for (const auto &c : g.free_mode_coefficients)
        {
          TrilinosWrappers::MPI::Vector v(system.dof_map.locally_owned,
                                          system.comm);
          for (const auto &piece : g.pieces)
            {
              const unsigned int b     = piece.first;
              const NodalData   &nd    = system.nodal_data[b];
              const auto         first = system.dof_map.first_owned(b);
              for (unsigned int j = 0; j < nd.points.size(); ++j)
                if (system.bodies[b]->piece_of_owned_dof[j] == piece.second &&
                    !system.constraints.is_constrained(first + j))
                  {
                    double value = 0;
                    for (unsigned int m = 0; m < 6; ++m)
                      value += c[m] * rigid_mode_value(m,
                                                       nd.components[j],
                                                       nd.points[j],
                                                       g.centre,
                                                       g.size);
                    v(first + j) = value;
                  }
            }
          v.compress(VectorOperation::insert);
          result.push_back(v);
        }
    return result;
  }
} // namespace meshtie
