// hybridcell general part set: an L bracket with a gusset on one side and an uneven hole pattern
// (chiral, so its mirror image is a different part). Units mm. Written for this project.
difference() {
  union() {
    cube([110, 40, 6]);                       // base plate
    cube([6, 40, 70]);                        // upright
    translate([6, 34, 6]) rotate([90, 0, 0])  // gusset at the far edge only
      linear_extrude(height = 6) polygon([[0, 0], [45, 0], [0, 45]]);
  }
  translate([30, 12, -1]) cylinder(d = 8, h = 8, $fn = 32);
  translate([85, 28, -1]) cylinder(d = 12, h = 8, $fn = 32);
  translate([-1, 20, 52]) rotate([0, 90, 0]) cylinder(d = 10, h = 8, $fn = 32);
  translate([60, -1, -1]) cube([20, 10, 8]);  // notch on one edge
}
