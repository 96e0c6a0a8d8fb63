// A post standing on a plate, two parts meshed independently in one gmsh file
// (hexahedra by extrusion with layers): the post's cells (0.4 x 0.33) do not match
// the plate's (0.5 x 0.5) on the joint, where meshtie ties them.
// Mesh: gmsh -3 post-on-plate.geo -format msh2 -o post-on-plate.msh
Point(1) = {0, 0, 0, 1};
l[] = Extrude {4, 0, 0} {Point{1}; Layers{8};};
s[] = Extrude {0, 2, 0} {Line{l[1]}; Layers{4}; Recombine;};
v[] = Extrude {0, 0, 0.5} {Surface{s[1]}; Layers{2}; Recombine;};
Point(100) = {1, 0.5, 0.5, 1};
l2[] = Extrude {2, 0, 0} {Point{100}; Layers{5};};
s2[] = Extrude {0, 1, 0} {Line{l2[1]}; Layers{3}; Recombine;};
v2[] = Extrude {0, 0, 2} {Surface{s2[1]}; Layers{6}; Recombine;};
Physical Surface("base") = {s[1]};
Physical Surface("top") = {v2[0]};
Physical Volume("plate") = {v[1]};
Physical Volume("post") = {v2[1]};
