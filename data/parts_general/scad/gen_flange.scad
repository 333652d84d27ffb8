// hybridcell general part set: a pipe flange with five bolt holes, a locating lug and a keyway.
// Units mm. Written for this project.
difference() {
  union() {
    cylinder(d = 120, h = 14, $fn = 96);      // flange disc
    cylinder(d = 60, h = 50, $fn = 64);       // hub
    translate([50, -8, 0]) cube([24, 16, 14]); // locating lug
  }
  translate([0, 0, -1]) cylinder(d = 36, h = 60, $fn = 64);  // bore
  translate([0, 15, -1]) translate([-5, 0, 0]) cube([10, 8, 60]);  // keyway
  for (a = [30, 100, 170, 240, 310]) rotate([0, 0, a]) translate([45, 0, -1]) cylinder(d = 11, h = 20, $fn = 24);
}
