// The article's scene: three circles over a
// ground line. `|` is the union, min(a, b):
// the nearest surface decides every step.
let a = circle(0.42).translate([-0.7, 0.75]);
let b = circle(0.5).translate([0.55, -0.2]);
let c = circle(0.45).translate([1.7, 0.95]);

// the line y = -0.95, inside below it
let ground = half_plane([0.0, 1.0], 0.95);

a | b | c | ground
