// shapes-2d: a 2D scene. A script that ends with a 2D shape (or a figure) is a
// figure: `sdfray render` draws its distance field — orange outside, blue
// inside, bands of equal distance and the zero contour in white.

let ground = half_plane([0.0, 1.0], 1.2);
let sun = circle(0.45).translate([-1.9, 0.9]);
let house = (box2([0.6, 0.45]) | triangle2([-0.75, 0.45], [0.75, 0.45], [0.0, 1.05]))
    - box2([0.13, 0.22]).translate([0.0, -0.23]);
let trees = [];
for i in 0..3 {
    let x = 1.1 + i * 0.55;
    trees.push(equilateral_triangle(0.28).translate([x, -0.55 + 0.1 * i])
        .smooth_union(box2([0.05, 0.2]).translate([x, -0.95 + 0.1 * i]), 0.05));
}
let flower = star(0.25, 6, 3.0).translate([-1.3, -0.7]);
let path = segment([-0.05, -0.45], [-0.6, -1.2]).round(0.04);

figure(ground.smooth_union(house.translate([0.0, -0.75]), 0.1) | sun | union_all(trees) | flower | path)
    .view([0.0, 0.0], 3.4)
