#include "generated_meshes.h"

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace meshtie
{
  void
  make_box(const MeshParameters &m, Triangulation<3> &coarse)
  {
    if (m.grading.empty())
      GridGenerator::subdivided_hyper_rectangle(coarse,
                                                {m.subdivisions[0],
                                                 m.subdivisions[1],
                                                 m.subdivisions[2]},
                                                m.lower_corner,
                                                m.upper_corner,
                                                true);
    else
      {
        GridGenerator::subdivided_hyper_rectangle(
          coarse, m.box_step_sizes(), m.lower_corner, m.upper_corner, true);
        // the vertices on the upper faces exactly where they belong (the
        // steps are summed from the lower corner)
        for (auto &cell : coarse.active_cell_iterators())
          for (const auto v : cell->vertex_indices())
            for (unsigned int d = 0; d < 3; ++d)
              if (std::abs(cell->vertex(v)[d] - m.upper_corner[d]) <=
                  1e-12 * (m.upper_corner[d] - m.lower_corner[d]))
                cell->vertex(v)[d] = m.upper_corner[d];
      }
  }

  void
  make_cylinder(const MeshParameters &m, Triangulation<3> &coarse)
  {
    GridGenerator::subdivided_cylinder(
      coarse,
      m.n_axial_cells > 0 ?
        m.n_axial_cells :
        std::max(1u,
                 static_cast<unsigned int>(std::round(m.length / m.radius))),
      m.radius,
      m.length / 2);
  }

  void
  make_tube(const MeshParameters &m, Triangulation<3> &coarse)
  {
    if (m.sector_angle < 360)
      {
        // (r, theta, z) brick mapped to the sector; one cell through
        // the wall, as for the whole tube
        const double       angle = m.sector_angle * numbers::PI / 180.;
        const unsigned int n_theta =
          m.n_radial_cells > 0 ?
            m.n_radial_cells :
            std::max(1u,
                     static_cast<unsigned int>(
                       std::ceil(angle * (m.inner_radius + m.outer_radius) / 2 /
                                 (m.outer_radius - m.inner_radius))));
        const unsigned int n_z =
          m.n_axial_cells > 0 ?
            m.n_axial_cells :
            std::max(1u,
                     static_cast<unsigned int>(std::round(
                       m.length / (m.outer_radius - m.inner_radius))));
        GridGenerator::subdivided_hyper_rectangle(
          coarse,
          {1u, n_theta, n_z},
          Point<3>(m.inner_radius, 0, 0),
          Point<3>(m.outer_radius, angle, m.length),
          true);
        // colorized ids: 0 r=ri, 1 r=ro, 2 theta=0, 3 theta=angle, 4 z=0,
        // 5 z=L
        const types::boundary_id new_id[6] = {0, 1, 4, 5, 2, 3};
        for (const auto &cell : coarse.active_cell_iterators())
          for (const auto f : cell->face_indices())
            if (cell->face(f)->at_boundary())
              cell->face(f)->set_boundary_id(
                new_id[cell->face(f)->boundary_id()]);
        GridTools::transform(
          [](const Point<3> &p) {
            return Point<3>(p[0] * std::cos(p[1]), p[0] * std::sin(p[1]), p[2]);
          },
          coarse);
        return;
      }
    GridGenerator::cylinder_shell(coarse,
                                  m.length,
                                  m.inner_radius,
                                  m.outer_radius,
                                  m.n_radial_cells,
                                  m.n_axial_cells);
    const double r_mid = (m.inner_radius + m.outer_radius) / 2;
    for (const auto &cell : coarse.active_cell_iterators())
      for (const auto f : cell->face_indices())
        if (cell->face(f)->at_boundary())
          {
            // the radius of the face's vertices, which lie on the
            // cylinder (its straight centre lies inside: at
            // r cos(pi / n) for n cells around, below the middle
            // radius for a coarse tube, whose outer surface then
            // took the inner one's id)
            const Point<3> c = cell->face(f)->center();
            double         r = 0;
            for (const auto v : cell->face(f)->vertex_indices())
              r += std::hypot(cell->face(f)->vertex(v)[0],
                              cell->face(f)->vertex(v)[1]) /
                   cell->face(f)->n_vertices();
            types::boundary_id id;
            if (std::abs(c[2]) < 1e-10 * m.length)
              id = 2;
            else if (std::abs(c[2] - m.length) < 1e-10 * m.length)
              id = 3;
            else
              id = (r < r_mid ? 0 : 1);
            cell->face(f)->set_boundary_id(id);
          }
  }

  void
  grade_along_axis(const MeshParameters &m, Triangulation<3> &coarse)
  {
    // cylinders and tubes graded along their axis: the layers of vertices
    // (uniform as generated) moved to the graded positions
    {
      const unsigned int axis =
        m.source == MeshParameters::Source::cylinder ? 0 : 2;
      const double first = axis == 0 ? -m.length / 2 : 0.,
                   last  = first + m.length;
      std::vector<double> layers;
      for (const auto &v : coarse.get_vertices())
        layers.push_back(v[axis]);
      std::sort(layers.begin(), layers.end());
      const double tolerance = 1e-9 * m.length;
      layers.erase(std::unique(layers.begin(),
                               layers.end(),
                               [tolerance](const double a, const double b) {
                                 return std::abs(a - b) <= tolerance;
                               }),
                   layers.end());
      const std::vector<double> graded =
        m.axial_positions(first,
                          last,
                          static_cast<unsigned int>(layers.size() - 1));
      GridTools::transform(
        [&](const Point<3> &p) {
          Point<3>   q = p;
          const auto it =
            std::lower_bound(layers.begin(), layers.end(), p[axis] - tolerance);
          q[axis] = graded[it - layers.begin()];
          return q;
        },
        coarse);
    }
  }
} // namespace meshtie
