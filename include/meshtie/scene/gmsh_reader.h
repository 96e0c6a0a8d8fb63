/**
 * Reading gmsh files: an ASCII file of format 2.2 or 4.1 is checked line by
 * line (counts, tags, node references, element types, sections, physical
 * groups) before deal.II's reader sees it, every fault an InputError with the
 * file and line, and rewritten with every element lowered to its corners
 * (deal.II 9.4 reads first-order elements only); the nodes of second-order
 * hexahedra are kept for their geometry (gmsh_high_order.h).
 */
#ifndef meshtie_scene_gmsh_reader_h
#define meshtie_scene_gmsh_reader_h

#include <deal.II/base/point.h>

#include <set>
#include <string>
#include <vector>

namespace meshtie
{
  using namespace dealii;

  /** A gmsh file, with its second-order elements lowered to first order. */
  struct GmshFile
  {
    /** The file's text with every element reduced to its corner nodes. */
    std::string first_order_text;
    /** Nodes of the second-order hexahedra, in gmsh's order (27 or 20 each). */
    std::vector<std::vector<Point<3>>> high_order_hexes;
    /** gmsh element type of each of those hexahedra: 12 (hex27) or 17 (hex20). */
    std::vector<int> hex_types;
  };

  /**
   * The physical groups a body reads a gmsh file with. gmsh lets an entity be
   * in several physical groups (format 4.1: several physical tags on its
   * $Entities line; format 2.2: the element written once per group), deal.II
   * gives a cell one material id and a face one boundary id: the entity is
   * read with the one of its groups the run uses, so that every name finds
   * it, and two groups the run uses on one entity are an error.
   */
  struct GmshGroups
  {
    /** Physical volumes that are bodies of the run. */
    std::set<int> volumes;
    /** Physical surfaces this body's conditions, contact surfaces and local refinement name. */
    std::set<int> surfaces;
  };

  /**
   * Read an ASCII gmsh file (format 2.2 or 4.1). Elements of order above two
   * and binary files are refused with an InputError naming @p what; an entity
   * in several physical groups is read with the one of @p groups.
   */
  GmshFile
  read_gmsh_file(const std::string &file_name,
                 const std::string &what,
                 const GmshGroups & groups = GmshGroups());
} // namespace meshtie

#endif
