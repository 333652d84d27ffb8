// hybridcell general part set: a lever with two bosses of different size, a web with a slot and
// a clamp slit. Units mm. Written for this project.
difference() {
  union() {
    cylinder(d = 44, h = 30, $fn = 64);                      // large boss
    translate([140, 0, 0]) cylinder(d = 26, h = 18, $fn = 48); // small boss
    hull() {
      translate([0, 0, 0]) cylinder(d = 30, h = 10, $fn = 48);
      translate([140, 0, 0]) cylinder(d = 18, h = 10, $fn = 48);
    }
  }
  translate([0, 0, -1]) cylinder(d = 20, h = 40, $fn = 48);
  translate([140, 0, -1]) cylinder(d = 10, h = 30, $fn = 32);
  hull() { translate([55, 0, -1]) cylinder(d = 10, h = 20, $fn = 24); translate([95, 0, -1]) cylinder(d = 10, h = 20, $fn = 24); }
  translate([-30, -1.5, -1]) cube([20, 3, 40]);              // clamp slit
}
