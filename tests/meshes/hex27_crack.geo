// Two hex27 cells side by side (x = 0..1, 1..2); hex27_crack.msh is this mesh with the
// centre node of their shared face (1, 0.5, 0.5) replaced in the second cell by a new
// node at (1.1, 0.5, 0.5): the corners shared, the face not (issue #28, bad_input/gmsh_hex27_crack).
// Regenerate: gmsh -3 -order 2 hex27_crack.geo -format msh22 -o ok.msh, then give the
// second hexahedron (element type 12) a new node 0.1 off in x in place of (1, 0.5, 0.5).
Point(1)={0,0,0}; Point(2)={2,0,0}; Point(3)={2,1,0}; Point(4)={0,1,0};
Line(1)={1,2}; Line(2)={2,3}; Line(3)={3,4}; Line(4)={4,1};
Curve Loop(1)={1,2,3,4}; Plane Surface(1)={1};
Transfinite Curve{1,3}=3; Transfinite Curve{2,4}=2; Transfinite Surface{1}; Recombine Surface{1};
out[] = Extrude{0,0,1}{Surface{1}; Layers{1}; Recombine;};
Physical Volume("block") = {out[1]};
Physical Surface("bottom") = {1};
Physical Surface("top") = {out[0]};
