// cups.geo -- the six cup walls of the TADD cover plate, one STL surface mesh.
//
// Each cup is an open cylinder (side wall only; the disk closes it below and
// the plate, plate.geo, closes it above).  Cup k (k = 1..n_cups) has its axis
// parallel to z through
//     x_k = cup_circle_radius * cos(cup_phase + (k-1) * 2*Pi/n_cups)
//     y_k = cup_circle_radius * sin(cup_phase + (k-1) * 2*Pi/n_cups)
// and its wall spans  gap <= z <= gap + cup_height.
//
// The mesh is STRUCTURED and deliberately COARSE: in LIGGGHTS the mesh walls
// cost 85-95 % of the step time, and a structured 96-triangle cup ran 2-5x
// faster than an unstructured one.  Each wall is a regular polygon of
// cup_segments straight edges, whose vertices lie exactly on the circle of
// radius cup_radius, extruded in z with cup_rows layers; every quad is split
// into 2 triangles (no Recombine), i.e. 2*cup_segments*cup_rows triangles per
// cup (default 2*24*2 = 96, 576 for six cups).
//
// Normals point INTO each cup (towards its axis), i.e. towards the grains,
// like disk.geo (normal +z) and plate.geo (normal -z).  LIGGGHTS does not care
// about the side, but all three TADD meshes face the grain space.
//
// Units: metres.  Override any constant on the command line, e.g.
//   gmsh -2 -format stl -setnumber cup_circle_radius 0.09 meshes/cups.geo -o cups.stl

DefineConstant[
  // From the paper: cup diameter 50 mm, height 35 mm, six cups.
  cup_radius        = 0.025,   // [m] inner radius of a cup (50 mm diameter)
  cup_height        = 0.035,   // [m] height of the cup wall (35 mm)
  n_cups            = 6,       // number of cups, equally spaced on the circle
  // NOT from the paper (chosen, see meshes/README.md):
  cup_circle_radius = 0.080,   // [m] distance of the cup axes from the disk axis
                               //     (cups span 55..105 mm, inside the 125 mm disk)
  gap               = 0.0005,  // [m] clearance between disk (z=0) and cup bottom rim,
                               //     smaller than the smallest grain radius (millet 1.25 mm)
  cup_phase         = 0,       // [rad] angle of cup 1 from +x
  // Mesh resolution (coarse on purpose):
  cup_segments      = 24,      // straight segments around one cup (>= 3)
  cup_rows          = 2        // element rows up the wall (>= 1)
];

If (cup_segments < 3 || cup_rows < 1 || n_cups < 1)
  Error("cups.geo: need cup_segments >= 3, cup_rows >= 1, n_cups >= 1");
  Abort;
EndIf

Geometry.AutoCoherence = 1;   // merge coincident points (closes each ring)

For k In {0 : n_cups - 1}
  phi = cup_phase + k * 2 * Pi / n_cups;
  xc  = cup_circle_radius * Cos(phi);
  yc  = cup_circle_radius * Sin(phi);
  // Bottom rim: polygon vertices on the circle, first vertex on the outward
  // radial line of the cup, so every cup is the same up to a rotation.
  // Going CLOCKWISE (seen from +z) makes the extruded (+z) faces point inward.
  pts[] = {};
  For j In {0 : cup_segments - 1}
    a = phi - j * 2 * Pi / cup_segments;
    pts[j] = newp;
    Point(pts[j]) = {xc + cup_radius * Cos(a), yc + cup_radius * Sin(a), gap};
  EndFor
  lns[] = {};
  For j In {0 : cup_segments - 1}
    lns[j] = newl;
    Line(lns[j]) = {pts[j], pts[(j + 1) % cup_segments]};
  EndFor
  Transfinite Curve{lns[]} = 2;   // one mesh edge per polygon side
  Extrude {0, 0, cup_height} { Curve{lns[]}; Layers{cup_rows}; }
EndFor

Mesh.RecombineAll = 0;            // keep triangles
Mesh.Binary = 0;              // ASCII STL (-format stl)
