// Unit cube meshed with tetrahedra: meshtie must reject it.
// Regenerate: gmsh -3 tet_cube.geo -format msh2 -o tet_cube.msh
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Mesh.CharacteristicLengthMax = 0.6;
Physical Surface(1) = {1, 2, 3, 4, 5, 6};
Physical Volume(1) = {1};
