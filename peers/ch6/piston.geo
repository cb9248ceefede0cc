// The chapter-7 piston (thesis Table 7.1; mrlab's datasets/params/ch7/piston.toml) in the
// meridian half-plane (x = r, y = z), for the GetDP comparison of mrlab's magnetostatic solver.
// Gmsh's OpenCASCADE kernel fragments the rectangles so every interface is a mesh edge; the
// mesh is unstructured (Frontal-Delaunay), h_dev in the device, growing to 5 mm in the air.
SetFactory("OpenCASCADE");
mm = 1e-3;
If (!Exists(h_dev)) h_dev = 0.1*mm; EndIf
rp = 15*mm; rc = 8*mm; lp = 30*mm; lc = 26*mm; g = 1*mm; tw = 1*mm; ch = 30*mm;
rb = rp + g; ro = rb + tw; zc = lp/2 + ch;
// the same air box as mrlab: 5 device sizes out radially, 4 beyond the chambers axially
dev = (ro > lp) ? ro : lp;
ra = 5*dev; za = zc + 4*dev;
Rectangle(1) = {0, -za, 0, ra, 2*za};
Rectangle(2) = {0, -zc, 0, rb, 2*zc};
Rectangle(3) = {rb, -zc, 0, tw, 2*zc};
Rectangle(4) = {0, -lp/2, 0, rp, lp};
Rectangle(5) = {rc, -lc/2, 0, rp - rc, lc};
BooleanFragments{ Surface{1}; Delete; }{ Surface{2, 3, 4, 5}; Delete; }
e = 1e-5; // 0.01 mm: above the kernel's bounding-box slack, below every feature
coil() = Surface In BoundingBox{rc - e, -lc/2 - e, -e, rp + e, lc/2 + e, e};
core() = Surface In BoundingBox{-e, -lp/2 - e, -e, rp + e, lp/2 + e, e};
core() -= coil();
wall() = Surface In BoundingBox{rb - e, -zc - e, -e, ro + e, zc + e, e};
fluid() = Surface In BoundingBox{-e, -zc - e, -e, rb + e, zc + e, e};
fluid() -= core();
fluid() -= coil();
all() = Surface{:};
air() = all();
air() -= coil(); air() -= core(); air() -= wall(); air() -= fluid();
Physical Surface("core", 1) = core();
Physical Surface("coil", 2) = coil();
Physical Surface("fluid", 3) = fluid();
Physical Surface("wall", 4) = wall();
Physical Surface("air", 5) = air();
// psi = 0 on the axis and on the outer boundary
axis() = Curve In BoundingBox{-e, -za - e, -e, e, za + e, e};
outer() = Curve In BoundingBox{ra - e, -za - e, -e, ra + e, za + e, e};
top() = Curve In BoundingBox{-e, za - e, -e, ra + e, za + e, e};
bot() = Curve In BoundingBox{-e, -za - e, -e, ra + e, -za + e, e};
Physical Curve("dirichlet", 10) = {axis(), outer(), top(), bot()};
Field[1] = Box;
Field[1].VIn = h_dev; Field[1].VOut = 5*mm;
Field[1].XMin = 0; Field[1].XMax = ro + 1*mm;
Field[1].YMin = -lp/2 - 3*mm; Field[1].YMax = lp/2 + 3*mm;
Field[1].Thickness = 20*mm;
Background Field = 1;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.MeshSizeFromCurvature = 0;
