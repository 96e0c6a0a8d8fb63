// Unit cube of 2 x 2 x 2 hexahedra for the gmsh import tests.
// Physical surface 1: z = 0, physical surface 2: z = 1, other faces: id 0.
// Regenerate: gmsh -3 hex_cube.geo -format msh2 -o hex_cube.msh
Point(1) = {0, 0, 0, 1};
l[] = Extrude {1, 0, 0} {Point{1}; Layers{2};};
s[] = Extrude {0, 1, 0} {Line{l[1]}; Layers{2}; Recombine;};
v[] = Extrude {0, 0, 1} {Surface{s[1]}; Layers{2}; Recombine;};
Physical Surface(1) = {s[1]};
Physical Surface(2) = {v[0]};
Physical Volume(1) = {v[1]};
