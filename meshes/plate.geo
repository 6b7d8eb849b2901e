// plate.geo -- the cover plate of the TADD that closes the tops of the cups.
//
// A flat STRUCTURED POLAR annulus at z = gap + cup_height (the top rim of the
// cup walls, cups.geo), centred on the disk axis, covering every cup with a
// margin plate_margin:
//     inner radius  r_in  = cup_circle_radius - cup_radius - plate_margin  (>= 0)
//     outer radius  r_out = cup_circle_radius + cup_radius + plate_margin
// (defaults 50 mm and 110 mm).  If r_in comes out <= 0 the plate is a full
// disk (the innermost ring becomes a fan around the axis).  The outer edge is a
// polygon of plate_segments sides; its inner (apothem) radius
// r_out*cos(Pi/plate_segments) must stay >= cup_circle_radius + cup_radius, which
// holds for the defaults (109.06 mm >= 105 mm).
//     triangles = 2*plate_segments*plate_rings  (default 2*24*2 = 96;
//                 one fan ring fewer if r_in = 0)
//
// Normal: -z (DOWN, facing the grains in the cups), like disk.geo (+z) and
// cups.geo (inward): every TADD mesh faces the grain space.  Built by rotating
// a radial line running from the outer to the inner radius counter-clockwise.
//
// The cup geometry constants must match cups.geo (meshes/meshes.mk passes the
// same values to both).  Units: metres.  Override with -setnumber NAME VALUE.

DefineConstant[
  cup_radius        = 0.025,   // [m] cup radius (50 mm diameter, paper)
  cup_height        = 0.035,   // [m] cup height (35 mm, paper)
  cup_circle_radius = 0.080,   // [m] radius of the circle of cup centres (NOT from the paper)
  gap               = 0.0005,  // [m] disk-to-cup clearance (NOT from the paper)
  plate_margin      = 0.005,   // [m] plate overhang beyond the cups, radially
  plate_segments    = 24,      // sectors around the axis (multiple of 4; >= 8)
  plate_rings       = 2        // rings from r_in to r_out (>= 1)
];

If (plate_segments < 8 || plate_segments % 4 != 0 || plate_rings < 1)
  Error("plate.geo: need plate_segments a multiple of 4 (>= 8) and plate_rings >= 1");
  Abort;
EndIf

plate_z = gap + cup_height;
r_in  = cup_circle_radius - cup_radius - plate_margin;
If (r_in < 0)
  r_in = 0;
EndIf
r_out = cup_circle_radius + cup_radius + plate_margin;

Geometry.AutoCoherence = 1;

Point(1) = {r_out, 0, plate_z};
Point(2) = {r_in,  0, plate_z};
Line(1) = {1, 2};                            // outer -> inner: normal -z
Transfinite Curve{1} = plate_rings + 1;

c = 1;
For q In {1 : 4}
  e[] = Extrude {{0, 0, 1}, {0, 0, 0}, Pi / 2} { Curve{c}; Layers{plate_segments / 4}; };
  c = e[0];
EndFor

Mesh.RecombineAll = 0;
Mesh.Binary = 0;              // ASCII STL (-format stl)
