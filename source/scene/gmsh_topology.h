/**
 * gmsh's second-order hexahedra (private to scene/): the corners of each
 * mid-edge node (nodes 8-19 of hex20 and hex27) and of each face centre
 * (nodes 20-25 of hex27), in gmsh's node order. The deck writer
 * (abaqus_deck_write.cc) and the hex27/hex20 geometry (gmsh_high_order.cc)
 * read the same tables.
 */
#ifndef meshtie_scene_gmsh_topology_h
#define meshtie_scene_gmsh_topology_h

namespace meshtie
{
  inline constexpr int gmsh_hex_edges[12][2] = {{0, 1},
                                                {0, 3},
                                                {0, 4},
                                                {1, 2},
                                                {1, 5},
                                                {2, 3},
                                                {2, 6},
                                                {3, 7},
                                                {4, 5},
                                                {4, 7},
                                                {5, 6},
                                                {6, 7}};
  inline constexpr int gmsh_hex_faces[6][4]  = {{0, 1, 2, 3},
                                                {0, 1, 4, 5},
                                                {0, 3, 4, 7},
                                                {1, 2, 5, 6},
                                                {2, 3, 6, 7},
                                                {4, 5, 6, 7}};
} // namespace meshtie

#endif
