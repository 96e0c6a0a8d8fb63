// An entity in several physical groups (issue #28): the volume is "part" and "all", the
// surfaces z = 0 and z = 1 are "bottom" / "top" and both are "ends" too.
// Regenerate: gmsh -3 cube_shared_groups.geo -format msh41 -o cube_shared_groups_41.msh
//        and: gmsh -3 cube_shared_groups.geo -format msh22 -o cube_shared_groups_22.msh
SetFactory("Built-in");
Point(1)={0,0,0}; Point(2)={1,0,0}; Point(3)={1,1,0}; Point(4)={0,1,0};
Line(1)={1,2}; Line(2)={2,3}; Line(3)={3,4}; Line(4)={4,1};
Curve Loop(1)={1,2,3,4}; Plane Surface(1)={1};
Transfinite Curve{1,2,3,4}=3; Transfinite Surface{1}; Recombine Surface{1};
out[] = Extrude{0,0,1}{Surface{1}; Layers{2}; Recombine;};
Physical Volume("part") = {out[1]};
Physical Volume("all") = {out[1]};
Physical Surface("bottom") = {1};
Physical Surface("top") = {out[0]};
Physical Surface("ends") = {1, out[0]};
