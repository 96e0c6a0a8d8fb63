/**
 * Reading gmsh files: an ASCII file of format 2.2 or 4.1 is checked line by
 * line (counts, tags, node references, element types, sections, physical
 * groups) before deal.II's reader sees it, every fault an InputError with the
 * file and line, and rewritten with every element lowered to its corners
 * (deal.II 9.4 reads first-order elements only); the nodes of second-order
 * hexahedra are kept for their geometry (gmsh_high_order.h). A file is read
 * and checked once (check_gmsh_file_once, kept for the run) and lowered per
 * body with the physical groups that body uses (lower_gmsh_file).
 */
#ifndef meshtie_scene_gmsh_reader_h
#define meshtie_scene_gmsh_reader_h

#include <deal.II/base/point.h>

#include <memory>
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
    /** gmsh element type of each of those hexahedra: 12 (hex27) or 17 (hex20).
     */
    std::vector<int> hex_types;
    /** The physical tag each entity in several groups was read with
     * (lower_gmsh_file). */
    std::vector<int> choices;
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
    /** Physical surfaces this body's conditions, contact surfaces and local
     * refinement name. */
    std::set<int> surfaces;
  };

  /**
   * A gmsh file read and checked, its elements lowered to first order, with
   * the physical group of every entity in several groups still open (defined
   * in gmsh_reader.cc).
   */
  struct CheckedGmshFile;

  /**
   * Read and check a gmsh file: ASCII 2.2 and 4.1 line by line, binary files
   * and the other versions gmsh writes through the gmsh library's ASCII 4.1
   * conversion; elements of order above two are refused. Every fault is an
   * InputError naming @p what, the file and the line.
   */
  std::shared_ptr<const CheckedGmshFile>
  check_gmsh_file(const std::string &file_name, const std::string &what);

  /**
   * check_gmsh_file, once per file and run: a file already read (the same
   * name, device, inode, size and modification time) is not read again. The
   * bodies of one file, the cycles of a run and the estimate's p + 1 scene
   * share one reading.
   */
  std::shared_ptr<const CheckedGmshFile>
  check_gmsh_file_once(const std::string &file_name, const std::string &what);

  /**
   * The first-order text of a checked file for one body: an entity in
   * several physical groups is read with the one of @p groups (two of them
   * are an InputError naming @p what).
   */
  GmshFile
  lower_gmsh_file(const CheckedGmshFile &file,
                  const std::string     &what,
                  const GmshGroups      &groups);

  /** check_gmsh_file and lower_gmsh_file in one (not kept). */
  GmshFile
  read_gmsh_file(const std::string &file_name,
                 const std::string &what,
                 const GmshGroups  &groups = GmshGroups());
} // namespace meshtie

#endif
