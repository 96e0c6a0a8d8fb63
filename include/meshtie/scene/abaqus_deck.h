/**
 * CalculiX / Abaqus input decks (`.inp`): the deck is read keyword by
 * keyword and translated into what meshtie reads anyway, a gmsh file (one
 * named physical volume per body, one named physical surface per face set the
 * deck's conditions, loads and ties use) and the parameter text that runs it
 * (`Bodies from file`, materials, boundary conditions, tie pairs, analyses).
 *
 * Read: *NODE, *ELEMENT (C3D8, C3D20, C3D20R, C3D27 and their H/I/R
 * variants), *NSET, *ELSET (GENERATE too), *SURFACE (TYPE=ELEMENT faces
 * S1..S6, TYPE=NODE), *MATERIAL with *ELASTIC (isotropic) and *DENSITY,
 * *SOLID SECTION (one body per section, split into its connected parts),
 * *TIE, *BOUNDARY, *CLOAD, *DLOAD (Pn pressure, GRAV), *STEP with *STATIC or
 * *FREQUENCY, *END STEP, *INCLUDE; output requests and *HEADING are noted and
 * skipped, anything else is refused by name with its file and line.
 *
 * meshtie prescribes displacements and applies loads on surfaces: a node set
 * of *BOUNDARY or *CLOAD becomes the faces of the body all of whose nodes are
 * in the set, and a set with nodes on no such face (a point support, an edge,
 * interior nodes) is refused. The nodal forces of one *CLOAD on a connected
 * set of faces are applied as the uniform traction of the same total force.
 * Sections that share nodes become bodies tied on their common faces.
 */
#ifndef meshtie_scene_abaqus_deck_h
#define meshtie_scene_abaqus_deck_h

#include <string>
#include <vector>

namespace meshtie
{
  /** A deck translated into meshtie's inputs. */
  struct DeckTranslation
  {
    /** Parameter text; its 'Bodies from file' names @p mesh_name of
     * translate_abaqus_deck(). */
    std::string parameters;
    /** The bodies' gmsh file (format 2.2, ASCII). */
    std::string mesh;
    /** What the run should know: keywords skipped, approximations ('Warning:
     * ...' first). */
    std::vector<std::string> notes;
    /** Counts for the report. */
    unsigned int n_nodes = 0, n_elements = 0, n_bodies = 0, n_ties = 0;
  };

  /** Whether @p file_name names a CalculiX/Abaqus deck (ends in '.inp', any
   * case). */
  bool
  is_abaqus_deck(const std::string &file_name);

  /**
   * Read the deck @p file_name (with its *INCLUDE files, resolved against the
   * including file's folder) and translate it; the parameter text reads the
   * mesh from @p mesh_name. Every fault is an InputError naming the file and
   * line and what meshtie expected.
   */
  DeckTranslation
  translate_abaqus_deck(const std::string &file_name,
                        const std::string &mesh_name);
} // namespace meshtie

#endif
