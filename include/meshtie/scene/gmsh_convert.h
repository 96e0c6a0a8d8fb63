/**
 * gmsh files that meshtie's own reader does not parse (binary files, format
 * versions other than 2.2 and 4.1) converted by the gmsh library (libgmsh,
 * the API deal.II is built with) into ASCII format 4.1, every element and
 * entity of the file kept, so that one checked reader (gmsh_reader.h) sees
 * every mesh.
 */
#ifndef meshtie_scene_gmsh_convert_h
#define meshtie_scene_gmsh_convert_h

#include <string>

namespace meshtie
{
  /**
   * The text of the gmsh file @p file_name as ASCII format 4.1, written by
   * the gmsh library. A file the library cannot read is an InputError that
   * starts with @p what and quotes the library's message.
   */
  std::string
  gmsh_ascii_text(const std::string &file_name, const std::string &what);
} // namespace meshtie

#endif
