// disk.geo -- the abrasive disk of the TADD: one flat mesh at z = 0.
//
// The whole disk (radius disk_radius, centre at the origin, axis z) as a
// STRUCTURED POLAR mesh: disk_rings equal-width rings x disk_segments equal
// sectors.  The innermost ring is a fan of disk_segments triangles around the
// centre, every other ring has 2*disk_segments triangles:
//     triangles = disk_segments * (2*disk_rings - 1)     (24*7 = 168; the deck's 12*3 = 36)
// All vertices lie exactly on the ring circles (r = i*disk_radius/disk_rings).
// Coarse on purpose (mesh walls dominate LIGGGHTS step time); the rings keep
// the elements compact (no 125 mm long slivers), smallest angle 14 deg (24 x 4).
//
// Normal: +z (UP, towards the grains), by construction (a radial line from the
// centre outward, rotated counter-clockwise about +z).
//
// The disk spins about z; in LIGGGHTS this is done with the fix mesh/surface
// keyword  surface_ang_vel origin 0 0 0 axis 0 0 1 omega W  (the mesh itself
// stays put, so it can be this coarse).
//
// Units: metres.  Override on the command line with -setnumber NAME VALUE.

DefineConstant[
  disk_radius   = 0.125,  // [m] abrasive disk radius (250 mm diameter, paper)
  disk_segments = 24,     // sectors around the axis (multiple of 4; >= 8)
  disk_rings    = 4       // rings from centre to rim (>= 1)
];

If (disk_segments < 8 || disk_segments % 4 != 0 || disk_rings < 1)
  Error("disk.geo: need disk_segments a multiple of 4 (>= 8) and disk_rings >= 1");
  Abort;
EndIf

Geometry.AutoCoherence = 1;   // merge the seam of the last quarter with the first

Point(1) = {0, 0, 0};
Point(2) = {disk_radius, 0, 0};
Line(1) = {1, 2};
Transfinite Curve{1} = disk_rings + 1;     // ring vertices at i*R/disk_rings

// Four quarter-turn rotational extrusions (gmsh needs angles < Pi); the point
// on the axis collapses, so the first ring becomes a fan of triangles.
c = 1;
For q In {1 : 4}
  e[] = Extrude {{0, 0, 1}, {0, 0, 0}, Pi / 2} { Curve{c}; Layers{disk_segments / 4}; };
  c = e[0];
EndFor

Mesh.RecombineAll = 0;        // keep triangles
Mesh.Binary = 0;              // ASCII STL (-format stl)
