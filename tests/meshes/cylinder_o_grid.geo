// Regenerate: gmsh -3 -order 2 -setnumber N 12 -setnumber NZ 1 cylinder_o_grid.geo -o cylinder_hex27.msh
//        and: gmsh -3 -order 2 -setnumber N 12 -setnumber NZ 1 -setnumber Mesh.SecondOrderIncomplete 1 cylinder_o_grid.geo -o cylinder_hex20.msh
// Solid cylinder, radius 1, length 2 (axis z), O-grid of hexahedra:
// an inner square and four curved blocks, N cells per quarter circle.
// Second-order elements: gmsh -3 -order 2 (hex27); with
// -setnumber Mesh.SecondOrderIncomplete 1 (hex20).
If (!Exists(N))
  N = 2;
EndIf
If (!Exists(NZ))
  NZ = 2;
EndIf
R = 1; a = 0.45; L = 2;
Point(1) = {0, 0, 0};
Point(2) = {a, a, 0}; Point(3) = {-a, a, 0}; Point(4) = {-a, -a, 0}; Point(5) = {a, -a, 0};
c = R / Sqrt(2);
Point(6) = {c, c, 0}; Point(7) = {-c, c, 0}; Point(8) = {-c, -c, 0}; Point(9) = {c, -c, 0};
Line(1) = {2, 3}; Line(2) = {3, 4}; Line(3) = {4, 5}; Line(4) = {5, 2};
Circle(5) = {6, 1, 7}; Circle(6) = {7, 1, 8}; Circle(7) = {8, 1, 9}; Circle(8) = {9, 1, 6};
Line(9) = {2, 6}; Line(10) = {3, 7}; Line(11) = {4, 8}; Line(12) = {5, 9};
Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};
Curve Loop(2) = {1, 10, -5, -9}; Plane Surface(2) = {2};
Curve Loop(3) = {2, 11, -6, -10}; Plane Surface(3) = {3};
Curve Loop(4) = {3, 12, -7, -11}; Plane Surface(4) = {4};
Curve Loop(5) = {4, 9, -8, -12}; Plane Surface(5) = {5};
Transfinite Curve{1:8} = N + 1;
Transfinite Curve{9:12} = N + 1;
Transfinite Surface{1:5};
Recombine Surface{1:5};
out[] = Extrude {0, 0, L} { Surface{1:5}; Layers{NZ}; Recombine; };
// out: [0] top of 1, [1] volume 1, [2..5] sides; then 6 entries per further surface
Physical Surface("bottom") = {1:5};
Physical Surface("top") = {out[0], out[6], out[12], out[18], out[24]};
Physical Surface("hull") = {out[10], out[16], out[22], out[28]};
Physical Volume("rod") = {out[1], out[7], out[13], out[19], out[25]};
