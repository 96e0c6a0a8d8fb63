#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>

#include <deal.II/distributed/shared_tria.h>
#include <deal.II/distributed/tria.h>

#include <deal.II/dofs/dof_renumbering.h>
#include <deal.II/dofs/dof_tools.h>

#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_tools.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q_cache.h>
#include <deal.II/fe/mapping_q_eulerian.h>

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_in.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>

#include <meshtie/base/exceptions.h>
#include <meshtie/scene/body.h>
#include <meshtie/scene/memory_estimate.h>
#include <meshtie/scene/mesh_check.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

// A body's mesh from a gmsh file: the file read (checked once, lowered per
// body), and with 'Physical volume' the cells of that volume taken out of
// the file's whole mesh.
namespace meshtie
{
  void
  Body::select_volume(const Triangulation<3>  &whole,
                      const types::material_id volume,
                      Triangulation<3>        &part) const
  {
    // the cells of the physical volume (gmsh's physical tag is deal.II's
    // material id), with the boundary ids of their faces on the file's
    // boundary; faces that the part shares with other parts of the file
    // become boundary faces with id 0 (deal.II's default), where ties find them
    std::vector<Point<3>>        vertices = whole.get_vertices();
    std::vector<CellData<3>>     cells;
    SubCellData                  faces;
    std::set<types::material_id> present;
    for (const auto &cell : whole.active_cell_iterators())
      {
        present.insert(cell->material_id());
        if (cell->material_id() != volume)
          continue;
        CellData<3> c;
        for (const unsigned int v : cell->vertex_indices())
          c.vertices[v] = cell->vertex_index(v);
        c.material_id = cell->material_id();
        cells.push_back(c);
        for (const unsigned int f : cell->face_indices())
          if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() != 0)
            {
              CellData<2> q;
              for (const unsigned int v : cell->face(f)->vertex_indices())
                q.vertices[v] = cell->face(f)->vertex_index(v);
              q.boundary_id = cell->face(f)->boundary_id();
              faces.boundary_quads.push_back(q);
            }
      }
    if (parameters.mesh.every_volume_a_body)
      {
        // 'Bodies from file': cells of a physical volume without a name
        // would belong to no body
        std::set<types::material_id> named;
        for (const auto &n : parameters.mesh.gmsh_physical_names(3))
          named.insert(static_cast<types::material_id>(n.second));
        for (const auto t : present)
          if (named.count(t) == 0)
            {
              unsigned int n = 0;
              Point<3>     where;
              for (const auto &cell : whole.active_cell_iterators())
                if (cell->material_id() == t && n++ == 0)
                  where = cell->center();
              std::ostringstream o;
              o << "the gmsh file '" << parameters.mesh.file_name
                << "' of 'Bodies from file' has " << n
                << " cells in physical volume " << t
                << " (the first centred at (" << where[0] << ", " << where[1]
                << ", " << where[2]
                << ")), which has no name in $PhysicalNames; 'Bodies from file' makes a body of "
                   "each named physical volume, so those cells would be left out. Name the "
                   "volume in gmsh (Physical Volume(\"part\", "
                << t << ") = {...};) or remove it from the file.";
              throw InputError(o.str());
            }
      }
    if (cells.empty())
      {
        std::string have;
        for (const auto t : present)
          have += (have.empty() ? "" : ", ") + std::to_string(t);
        throw InputError(
          "Body '" + parameters.name +
          "', subsection Mesh, entry 'Physical "
          "volume': the gmsh file '" +
          parameters.mesh.file_name + "' has no cells in physical volume " +
          std::to_string(volume) + " ('" + parameters.mesh.physical_volume +
          "'); its cells are in "
          "the physical volumes " +
          have + ".");
      }
    GridTools::delete_unused_vertices(vertices, cells, faces);
    part.create_triangulation(vertices, cells, faces);
  }

  void
  Body::read_gmsh_mesh(Triangulation<3> &coarse)
  {
    const MeshParameters &m      = parameters.mesh;
    const int             volume = m.physical_volume_tag(parameters.name);
    // second-order elements are lowered to their corners for
    // deal.II's reader; their other nodes define the geometry
    GmshGroups groups;
    groups.volumes  = m.run_volume_tags;
    groups.surfaces = m.used_surface_tags;
    if (volume >= 0)
      groups.volumes.insert(volume);
    const std::string what    = "Body '" + parameters.name + "'";
    const auto        checked = check_gmsh_file_once(m.file_name, what);
    const GmshFile    file    = lower_gmsh_file(*checked, what, groups);
    const auto        read    = [&](Triangulation<3> &into) {
      try
        {
          // deal.II's own reader (formats 2.2 and 4.1): physical tags
          // become boundary and material ids
          GridIn<3> grid_in;
          grid_in.attach_triangulation(into);
          std::istringstream in(file.first_order_text);
          grid_in.read_msh(in);
        }
      catch (const ExceptionBase &e)
        {
          std::ostringstream o;
          e.print_info(o);
          throw InputError(
            what + ": cannot read the gmsh file '" + m.file_name +
            "' ('File name' in subsection Mesh): " + Utilities::trim(o.str()));
        }
    };
    // the bodies of one file cut their volumes out of one mesh of
    // it, made once for each way the file's entities in several
    // physical groups are read (one, unless bodies choose apart)
    static std::vector<std::tuple<std::shared_ptr<const CheckedGmshFile>,
                                  std::vector<int>,
                                  std::unique_ptr<Triangulation<3>>>>
                            meshes;
    const Triangulation<3> *whole_mesh = nullptr;
    if (volume >= 0)
      {
        for (const auto &w : meshes)
          if (std::get<0>(w) == checked && std::get<1>(w) == file.choices)
            whole_mesh = std::get<2>(w).get();
        if (whole_mesh == nullptr)
          {
            auto whole = std::make_unique<Triangulation<3>>();
            read(*whole);
            whole_mesh = whole.get();
            meshes.emplace_back(checked, file.choices, std::move(whole));
          }
      }
    else
      read(coarse);
    // (checked before a volume is cut out: deal.II's vertex
    // clean-up crashed on a tetrahedral volume)
    MESHTIE_REQUIRE(
      (volume < 0 ? coarse : *whole_mesh).all_reference_cells_are_hyper_cube(),
      "Body '" + parameters.name + "': the gmsh file '" + m.file_name +
        "' contains non-hexahedral cells (tetrahedra, prisms or "
        "pyramids); meshtie needs all-hexahedral meshes. Re-mesh the "
        "part with hexahedra (in gmsh for example with "
        "'Mesh.RecombineAll = 1; Mesh.Recombine3DAll = 1;' or a "
        "transfinite, recombined extrusion).");
    if (volume >= 0)
      select_volume(*whole_mesh,
                    static_cast<types::material_id>(volume),
                    coarse);
    high_order.initialize(coarse, file, what);
    MESHTIE_REQUIRE(coarse.n_active_cells() > 0,
                    "Body '" + parameters.name + "': the gmsh file '" +
                      m.file_name + "' contains no volume cells.");
  }
} // namespace meshtie
