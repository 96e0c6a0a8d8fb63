// Regenerate: gmsh -3 -order 2 tube_five_arcs.geo -o tube_hex27.msh
//   tied pair: gmsh -3 -order 2 -setnumber RO 1.5 tube_five_arcs.geo -o tube_inner_hex27.msh
//              gmsh -3 -order 2 -setnumber RI 1.5 -setnumber N 3 tube_five_arcs.geo -o tube_outer_hex27.msh
// Thick-walled tube, inner radius RI = 1, outer radius RO = 2, length 1 (axis z):
// 5 arcs of 72 degrees with N cells each around, one cell through the wall
// and along the axis (the mesh of meshtie's generated 'tube' for N = 2).
// Second-order: gmsh -3 -order 2 tube.geo (hex27).
If (!Exists(N))
  N = 2;
EndIf
If (!Exists(RI))
  RI = 1;
EndIf
If (!Exists(RO))
  RO = 2;
EndIf
Point(1) = {0, 0, 0};
For k In {0:4}
  Point(2 + k) = {RI * Cos(2 * Pi * k / 5), RI * Sin(2 * Pi * k / 5), 0};
  Point(7 + k) = {RO * Cos(2 * Pi * k / 5), RO * Sin(2 * Pi * k / 5), 0};
EndFor
For k In {0:4}
  Circle(1 + k) = {2 + k, 1, 2 + (k + 1) % 5};
  Circle(6 + k) = {7 + k, 1, 7 + (k + 1) % 5};
  Line(11 + k) = {2 + k, 7 + k};
EndFor
For k In {0:4}
  Curve Loop(1 + k) = {11 + k, 6 + k, -(11 + (k + 1) % 5), -(1 + k)};
  Plane Surface(1 + k) = {1 + k};
EndFor
Transfinite Curve{1:10} = N + 1;
Transfinite Curve{11:15} = 2;
Transfinite Surface{1:5};
Recombine Surface{1:5};
out[] = Extrude {0, 0, 1} { Surface{1:5}; Layers{1}; Recombine; };
// per surface: top, volume, sides from the curves of its loop (radial,
// outer arc, radial, inner arc)
Physical Surface("inner") = {out[5], out[11], out[17], out[23], out[29]};
Physical Surface("outer") = {out[3], out[9], out[15], out[21], out[27]};
Physical Surface("ends") = {1:5, out[0], out[6], out[12], out[18], out[24]};
Physical Volume("tube") = {out[1], out[7], out[13], out[19], out[25]};
